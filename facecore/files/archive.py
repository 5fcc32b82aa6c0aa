"""Reading a project archive whose every size is checked before anything is decompressed.

A project file may come from anyone: its checksum only detects accidents, since a forger can
compute it too. So the zip directory is checked first (member count, compression method,
encryption, declared sizes against the limits), each ``.npy`` header is checked against its
member's declared size (a header claiming (1e11, 3) over 100 bytes is refused before any
allocation), and the JSON's nesting depth is measured before it is parsed. What the zip
module then decompresses is capped at the declared size, so memory stays bounded by the
limits below. Arrays are views of the decompressed bytes (no second copy).
"""
from __future__ import annotations

import io
import json
import math
import re
import zipfile

import numpy as np

MAX_MEMBERS = 65_535           # a plain zip's limit: projects are never zip64
MAX_MEMBER_BYTES = 1 << 30      # decompressed size of one member
MAX_TOTAL_BYTES = 1 << 30       # decompressed size of all members together
MAX_JSON_BYTES = 64 << 20
MAX_JSON_DEPTH = 100            # a real project nests about 10 deep (region sources of sources)
MAX_ROWS = 10_000_000           # rows of one array: vertices, triangles, region entries
_METHODS = {zipfile.ZIP_STORED: "stored", zipfile.ZIP_DEFLATED: "deflate"}
_DTYPE_KINDS = "fiub"           # numbers and booleans; never objects, complex, strings or records
_STRINGS = re.compile(rb'"(?:[^"\\]|\\.)*"')


class ArchiveError(Exception):
    """Why an archive is refused (the caller adds the file name)."""


def json_depth(text: bytes) -> int:
    """The deepest nesting of [ and { in JSON ``text`` (strings skipped); vectorised, no recursion."""
    codes = np.frombuffer(_STRINGS.sub(b'""', text), dtype=np.uint8)
    step = ((codes == 0x5B) | (codes == 0x7B)).astype(np.int32)
    step -= (codes == 0x5D) | (codes == 0x7D)
    return int(np.cumsum(step).max(initial=0))


class ProjectArchive:
    """The checked members of a project zip; ``json(name)`` and ``array(key)`` read them."""

    def __init__(self, data: bytes):
        try:
            self.zip = zipfile.ZipFile(io.BytesIO(data))
        except zipfile.BadZipFile as exc:
            raise ArchiveError(f"it is not a valid zip archive ({exc})") from None
        infos = self.zip.infolist()
        if len(infos) > MAX_MEMBERS:
            raise ArchiveError(f"it has {len(infos)} members, more than the limit of {MAX_MEMBERS}")
        total = 0
        self.members: dict[str, zipfile.ZipInfo] = {}
        for info in infos:
            if info.flag_bits & 0x1:
                raise ArchiveError(f"member {info.filename} is encrypted; projects are never encrypted")
            if info.compress_type not in _METHODS:
                raise ArchiveError(f"member {info.filename} uses compression method {info.compress_type}; "
                                   f"projects use only {' or '.join(_METHODS.values())}")
            if info.file_size > MAX_MEMBER_BYTES:
                raise ArchiveError(f"member {info.filename} declares {info.file_size} bytes, more than the "
                                   f"limit of {MAX_MEMBER_BYTES}")
            total += info.file_size
            self.members[info.filename] = info
        if total > MAX_TOTAL_BYTES:
            raise ArchiveError(f"its members declare {total} bytes in all, more than the limit of {MAX_TOTAL_BYTES}")

    def _info(self, name: str) -> zipfile.ZipInfo:
        info = self.members.get(name)
        if info is None:
            raise ArchiveError(f"member {name} is missing")
        return info

    def _read(self, info: zipfile.ZipInfo) -> bytes:
        try:
            with self.zip.open(info) as handle:
                # a bounded read: read() without a size lets one deflate call expand to 2 GB
                data = handle.read(info.file_size)
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, RuntimeError, NotImplementedError) as exc:
            raise ArchiveError(f"member {info.filename} cannot be read ({exc})") from None
        except Exception as exc:   # zlib.error and friends: a corrupt deflate stream
            raise ArchiveError(f"member {info.filename} is corrupt ({type(exc).__name__}: {exc})") from None
        if len(data) != info.file_size:
            raise ArchiveError(f"member {info.filename} holds {len(data)} bytes, not the {info.file_size} declared")
        return data

    def raw(self, name: str) -> bytes:
        """The bytes of member ``name`` (its declared size is within the limits already)."""
        return self._read(self._info(name))

    def json(self, name: str):
        """The JSON member ``name``, parsed after its size and nesting depth are checked."""
        info = self._info(name)
        if info.file_size > MAX_JSON_BYTES:
            raise ArchiveError(f"{name} has {info.file_size} bytes, more than the limit of {MAX_JSON_BYTES}")
        text = self._read(info)
        depth = json_depth(text)
        if depth > MAX_JSON_DEPTH:
            raise ArchiveError(f"{name} nests {depth} levels deep, more than the limit of {MAX_JSON_DEPTH}")
        try:
            return json.loads(text)
        except (ValueError, RecursionError) as exc:
            raise ArchiveError(f"{name} is not valid JSON ({exc})") from None

    def array(self, name: str, columns: int | None = None, kinds: str = _DTYPE_KINDS) -> np.ndarray:
        """The ``.npy`` member ``name`` as a read-only array (a view of the decompressed bytes).

        columns : 3 for (N, 3) arrays, None for (N,) ones; kinds : allowed dtype kinds
        ("f" floats, "iu" integers). The header's shape and dtype must account exactly for the
        member's declared size, and N must not exceed MAX_ROWS.
        """
        info = self._info(name)
        shape, dtype, fortran, offset = self._header(info)
        expect = "(N,)" if columns is None else f"(N, {columns})"
        if (columns is None and len(shape) != 1) or (columns is not None and (len(shape) != 2 or shape[1] != columns)):
            raise ArchiveError(f"array {name} has shape {shape}, expected {expect}")
        if shape[0] > MAX_ROWS:
            raise ArchiveError(f"array {name} declares {shape[0]} rows, more than the limit of {MAX_ROWS}")
        if dtype.kind not in kinds or dtype.itemsize > 8:
            raise ArchiveError(f"array {name} has dtype {dtype}, expected {_kind_names(kinds)}")
        raw = self._read(info)
        count = math.prod(shape)
        array = np.frombuffer(raw, dtype=dtype, count=count, offset=offset)
        return array.reshape(shape[::-1]).T if fortran else array.reshape(shape)

    def _header(self, info: zipfile.ZipInfo):
        try:
            with self.zip.open(info) as handle:
                version = np.lib.format.read_magic(handle)
                if version == (1, 0):
                    shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
                elif version in ((2, 0), (3, 0)):
                    shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
                else:
                    raise ValueError(f"unknown .npy version {version}")
                offset = handle.tell()
        except ArchiveError:
            raise
        except Exception as exc:   # ValueError, zlib.error, EOFError, BadZipFile: a damaged header
            raise ArchiveError(f"array {info.filename} has no valid .npy header ({type(exc).__name__}: {exc})") from None
        if dtype.hasobject or dtype.fields is not None or dtype.subdtype is not None:
            raise ArchiveError(f"array {info.filename} has dtype {dtype}: projects hold plain numbers only")
        if any(not isinstance(n, int) or n < 0 for n in shape):
            raise ArchiveError(f"array {info.filename} declares a bad shape {shape}")
        declared = offset + math.prod(shape) * dtype.itemsize
        if declared != info.file_size:
            raise ArchiveError(f"array {info.filename} declares shape {shape} of {dtype} ({declared} bytes) "
                               f"but the member holds {info.file_size} bytes")
        return shape, dtype, fortran, offset


def _kind_names(kinds: str) -> str:
    names = {"f": "floats", "i": "integers", "u": "unsigned integers", "b": "booleans"}
    return " or ".join(names[k] for k in kinds)
