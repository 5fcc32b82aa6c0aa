"""Reading VTK polygon meshes without VTK: legacy ``.vtk`` (POLYDATA, ASCII and binary) and
XML ``.vtp`` (ascii, base64 binary with or without zlib, appended raw or base64).

The file's point numbering is kept. Polygons are fanned into triangles, triangle strips
unrolled; vertices and lines are ignored. Point colours come from ``COLOR_SCALARS`` (legacy)
or a 3- or 4-component unsigned-char / float point array named like colours (XML).
Returns (points (V, 3) float64, colours (V, 3) in [0, 1] or None, triangles (F, 3) int64).
"""
from __future__ import annotations

import base64
import re
import zlib
from xml.etree import ElementTree

import numpy as np

from ..errors import FaceError
from .obj_ply import fan_polygons

_LEGACY_TYPES = {
    "bit": "u1", "unsigned_char": "u1", "char": "i1", "unsigned_short": "u2", "short": "i2",
    "unsigned_int": "u4", "int": "i4", "unsigned_long": "u8", "long": "i8", "float": "f4", "double": "f8",
    "vtktypeint64": "i8", "vtktypeuint64": "u8", "vtkidtype": "i8", "vtktypeint32": "i4",
}
_XML_TYPES = {"Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2", "Int32": "i4", "UInt32": "u4",
              "Int64": "i8", "UInt64": "u8", "Float32": "f4", "Float64": "f8"}


def _fan(counts: np.ndarray, flat: np.ndarray) -> np.ndarray:
    """(F, 3) triangles fanned from polygons given as sizes (P,) and their concatenated corners."""
    counts = np.asarray(counts, dtype=np.int64)
    if (counts < 0).any() or counts.sum() != len(flat):
        raise FaceError("the polygon list is inconsistent (sizes do not add up to the corners given)")
    return fan_polygons(flat, np.cumsum(counts) - counts, counts)[1].astype(np.int64)


def _strips(counts: np.ndarray, flat: np.ndarray) -> np.ndarray:
    """(F, 3) triangles of triangle strips (every other one flipped to keep the orientation)."""
    counts = np.asarray(counts, dtype=np.int64)
    starts = np.cumsum(counts) - counts
    n = np.maximum(counts - 2, 0)
    first = np.repeat(starts, n)
    k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    a, b, c = flat[first + k], flat[first + k + 1], flat[first + k + 2]
    odd = k % 2 == 1
    return np.stack([a, np.where(odd, c, b), np.where(odd, b, c)], axis=1).astype(np.int64)


# ---------------------------------------------------------------------------------------------
# legacy


class _Legacy:
    """A cursor over a legacy file: keyword lines, then ASCII numbers or big-endian binary."""

    def __init__(self, data: bytes):
        self.data = data
        self.pos = 0

    def line(self) -> str:
        while self.pos < len(self.data):
            end = self.data.find(b"\n", self.pos)
            end = len(self.data) if end < 0 else end
            text = self.data[self.pos:end].decode("latin-1").strip()
            self.pos = end + 1
            if text:
                return text
        return ""

    def numbers(self, count: int, dtype: str, binary: bool) -> np.ndarray:
        if binary:
            kind = np.dtype(">" + dtype)
            size = count * kind.itemsize
            if self.pos + size > len(self.data):
                raise FaceError(f"the file ends inside a block of {count} binary values")
            values = np.frombuffer(self.data, dtype=kind, count=count, offset=self.pos)
            self.pos += size
            if self.pos < len(self.data) and self.data[self.pos:self.pos + 1] == b"\n":
                self.pos += 1
            return values.astype(dtype)
        values, found = [], 0
        pattern = re.compile(rb"\S+")
        while found < count:
            end = self.data.find(b"\n", self.pos)
            end = len(self.data) if end < 0 else end
            if self.pos >= len(self.data):
                raise FaceError(f"the file ends after {found} of {count} values")
            tokens = pattern.findall(self.data, self.pos, end)
            self.pos = end + 1
            values.extend(tokens)
            found += len(tokens)
        if found != count:
            raise FaceError(f"expected {count} values, found {found} on their lines")
        try:
            return np.array(values, dtype=np.float64 if dtype[0] == "f" else np.int64)
        except ValueError as exc:
            raise FaceError(f"a number could not be read ({exc})") from None


def read_legacy_vtk(data: bytes):
    """Parse a legacy VTK POLYDATA file (see the module docstring)."""
    cursor = _Legacy(data)
    header = cursor.line()
    if not header.lower().startswith("# vtk datafile"):
        raise FaceError("not a legacy VTK file (its first line is not '# vtk DataFile Version ...')")
    cursor.line()  # title
    encoding = cursor.line().upper()
    if encoding not in ("ASCII", "BINARY"):
        raise FaceError(f"the third line must say ASCII or BINARY, got {encoding[:20]!r}")
    binary = encoding == "BINARY"
    dataset = cursor.line().split()
    if len(dataset) < 2 or dataset[0].upper() != "DATASET":
        raise FaceError("the DATASET line is missing")
    if dataset[1].upper() != "POLYDATA":
        raise FaceError(f"only POLYDATA datasets are meshes to read, this one is {dataset[1]}")
    points = colors = None
    triangles = []
    section = None
    n_points = 0
    while True:
        text = cursor.line()
        if not text:
            break
        words = text.split()
        key = words[0].upper()
        try:
            if key == "POINTS":
                n_points = int(words[1])
                kind = _LEGACY_TYPES[words[2].lower()]
                points = cursor.numbers(3 * n_points, kind, binary).reshape(-1, 3).astype(np.float64)
            elif key in ("POLYGONS", "TRIANGLE_STRIPS", "VERTICES", "LINES"):
                n_cells, size = int(words[1]), int(words[2])
                nxt = cursor.pos
                following = cursor.line().split()
                if following and following[0].upper() == "OFFSETS":  # the VTK 5.1+ layout
                    offsets = cursor.numbers(n_cells, _LEGACY_TYPES[following[1].lower()], binary).astype(np.int64)
                    conn_line = cursor.line().split()
                    if not conn_line or conn_line[0].upper() != "CONNECTIVITY":
                        raise FaceError(f"{key}: OFFSETS without CONNECTIVITY")
                    flat = cursor.numbers(size, _LEGACY_TYPES[conn_line[1].lower()], binary).astype(np.int64)
                    counts = np.diff(offsets)
                else:
                    cursor.pos = nxt
                    cells = cursor.numbers(size, "i4", binary).astype(np.int64)
                    counts, flat = _legacy_cells(cells, n_cells)
                if key == "POLYGONS":
                    triangles.append(_fan(counts, flat))
                elif key == "TRIANGLE_STRIPS":
                    triangles.append(_strips(counts, flat))
            elif key in ("POINT_DATA", "CELL_DATA"):
                section = key
            elif key == "COLOR_SCALARS":
                comps = int(words[2])
                n = n_points if section == "POINT_DATA" else _section_count(cursor, section)
                if binary:
                    values = cursor.numbers(n * comps, "u1", True).astype(np.float64) / 255.0
                else:
                    values = cursor.numbers(n * comps, "f8", False)
                if section == "POINT_DATA" and comps >= 3 and colors is None:
                    colors = np.clip(values.reshape(n, comps)[:, :3], 0.0, 1.0)
            elif key in ("SCALARS", "VECTORS", "NORMALS", "TEXTURE_COORDINATES", "TENSORS", "FIELD",
                         "LOOKUP_TABLE", "METADATA", "INFORMATION", "NAME", "DATA"):
                _skip(cursor, words, binary, section, n_points, len(np.concatenate(triangles)) if triangles else 0)
            else:
                raise FaceError(f"unknown keyword {words[0]!r}")
        except (IndexError, ValueError, KeyError) as exc:
            raise FaceError(f"the {words[0]} line {text[:40]!r} is malformed ({exc})") from None
    if points is None:
        raise FaceError("the file has no POINTS")
    faces = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)
    return points, colors, faces


def _legacy_cells(cells: np.ndarray, n_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Sizes (n,) and corners of the classic layout [k, i1..ik, k, ...], without a loop per cell
    when all cells have one size, else by walking the sizes (one step per cell, not per vertex)."""
    if n_cells == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    k = int(cells[0])
    if len(cells) == n_cells * (k + 1) and (cells[:: k + 1] == k).all():
        block = cells.reshape(n_cells, k + 1)
        return np.full(n_cells, k), block[:, 1:].ravel()
    starts = np.zeros(n_cells, dtype=np.int64)
    pos = 0
    for c in range(n_cells):  # mixed polygon sizes: each start depends on the previous size
        if pos >= len(cells):
            raise FaceError("the cell list is shorter than its cell count")
        starts[c] = pos
        pos += int(cells[pos]) + 1
    counts = cells[starts]
    keep = np.ones(len(cells), dtype=bool)
    keep[starts] = False
    return counts, cells[keep]


def _section_count(cursor, section) -> int:
    raise FaceError(f"COLOR_SCALARS outside POINT_DATA ({section}) is not supported")


def _skip(cursor: _Legacy, words: list[str], binary: bool, section, n_points: int, n_cells: int) -> None:
    """Step over an attribute block this reader does not use."""
    key = words[0].upper()
    n = n_points if section == "POINT_DATA" else n_cells
    if key == "SCALARS":
        comps = int(words[3]) if len(words) > 3 else 1
        nxt = cursor.pos
        table = cursor.line().split()
        if not (table and table[0].upper() == "LOOKUP_TABLE"):
            cursor.pos = nxt
        cursor.numbers(n * comps, _LEGACY_TYPES[words[2].lower()], binary)
    elif key in ("VECTORS", "NORMALS"):
        cursor.numbers(3 * n, _LEGACY_TYPES[words[2].lower()], binary)
    elif key == "TEXTURE_COORDINATES":
        cursor.numbers(int(words[2]) * n, _LEGACY_TYPES[words[3].lower()], binary)
    elif key == "TENSORS":
        cursor.numbers(9 * n, _LEGACY_TYPES[words[2].lower()], binary)
    elif key == "LOOKUP_TABLE":
        cursor.numbers(4 * int(words[2]), "u1" if binary else "f8", binary)
    elif key == "FIELD":
        for _ in range(int(words[2])):
            array = cursor.line().split()
            if array and array[0].upper() == "METADATA":
                array = cursor.line().split()
            comps, tuples = int(array[1]), int(array[2])
            cursor.numbers(comps * tuples, _LEGACY_TYPES[array[3].lower()], binary)
    elif key == "METADATA":
        while True:  # a METADATA block ends at an empty line
            end = cursor.data.find(b"\n", cursor.pos)
            end = len(cursor.data) if end < 0 else end
            text = cursor.data[cursor.pos:end].strip()
            cursor.pos = end + 1
            if not text or cursor.pos >= len(cursor.data):
                break
    # INFORMATION / NAME / DATA lines only appear inside METADATA


# ---------------------------------------------------------------------------------------------
# XML PolyData


def read_vtp(data: bytes):
    """Parse an XML VTK PolyData file (see the module docstring)."""
    appended = b""
    marker = data.find(b"<AppendedData")
    if marker >= 0:  # raw appended bytes are not XML: cut them out before parsing
        start = data.find(b"_", data.find(b">", marker)) + 1
        end = data.rfind(b"</AppendedData>")
        appended = data[start:end]
        data = data[: data.find(b">", marker) + 1] + b"</AppendedData></VTKFile>"
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as exc:
        raise FaceError(f"not a valid VTK XML file ({exc})") from None
    if root.tag != "VTKFile" or root.get("type") != "PolyData":
        raise FaceError(f"not a VTK PolyData file (type {root.get('type')!r})")
    header = "<u8" if root.get("header_type") == "UInt64" else "<u4"
    if root.get("byte_order", "LittleEndian") != "LittleEndian":
        header = header.replace("<", ">")
    compressed = root.get("compressor") is not None
    encoding = "raw"
    node = root.find("AppendedData")
    if node is not None:
        encoding = node.get("encoding", "raw")
    context = (header, compressed, appended, encoding, root.get("byte_order", "LittleEndian"))
    pieces = root.findall("PolyData/Piece")
    if not pieces:
        raise FaceError("the file has no PolyData Piece")
    all_points, all_colors, all_faces, offset = [], [], [], 0
    for piece in pieces:
        n = int(piece.get("NumberOfPoints", "0"))
        array = piece.find("Points/DataArray")
        if array is None:
            raise FaceError("a Piece has no Points")
        points = _xml_array(array, context).reshape(n, 3).astype(np.float64)
        faces = []
        for tag, unroll in (("Polys", _fan), ("Strips", _strips)):
            cells = piece.find(tag)
            if cells is None:
                continue
            arrays = {a.get("Name"): a for a in cells.findall("DataArray")}
            if "connectivity" not in arrays or "offsets" not in arrays:
                raise FaceError(f"{tag} needs connectivity and offsets arrays")
            flat = _xml_array(arrays["connectivity"], context).astype(np.int64)
            ends = _xml_array(arrays["offsets"], context).astype(np.int64)
            faces.append(unroll(np.diff(np.r_[0, ends]), flat))
        colors = None
        for candidate in piece.findall("PointData/DataArray"):
            name = (candidate.get("Name") or "").lower()
            comps = int(candidate.get("NumberOfComponents", "1"))
            if comps in (3, 4) and ("color" in name or "colour" in name or name in ("rgb", "rgba")):
                values = _xml_array(candidate, context).reshape(n, comps)[:, :3].astype(np.float64)
                colors = values / 255.0 if candidate.get("type") == "UInt8" else np.clip(values, 0.0, 1.0)
                break
        all_points.append(points)
        all_colors.append(colors)
        all_faces.append((np.concatenate(faces) if faces else np.zeros((0, 3), dtype=np.int64)) + offset)
        offset += n
    colors = None
    if all(c is not None for c in all_colors):
        colors = np.concatenate(all_colors)
    return np.concatenate(all_points), colors, np.concatenate(all_faces)


MAX_DECODED_BYTES = 1 << 30   # what one VTP array may decompress into


def _decode_block(raw: bytes, header: str, compressed: bool) -> bytes:
    """The bytes of one binary array after its header (zlib blocks joined when compressed)."""
    size = np.dtype(header).itemsize
    if not compressed:
        length = int(np.frombuffer(raw[:size], dtype=header)[0])
        return raw[size:size + length]
    n_blocks = int(np.frombuffer(raw[:size], dtype=header)[0])
    compressed_sizes = np.frombuffer(raw[size * 3:size * (3 + n_blocks)], dtype=header).astype(np.int64)
    pos = size * (3 + n_blocks)
    out, budget = [], MAX_DECODED_BYTES
    for length in compressed_sizes:  # one step per zlib block, a handful per array
        # bounded: a zlib bomb in a VTP block must not expand beyond the limit
        block = zlib.decompressobj().decompress(raw[pos:pos + length], budget + 1)
        budget -= len(block)
        if budget < 0:
            raise FaceError(f"a compressed array expands beyond {MAX_DECODED_BYTES} bytes")
        out.append(block)
        pos += length
    return b"".join(out)


def _b64(text: bytes, start: int, n_bytes: int) -> tuple[bytes, int]:
    """Decode ``n_bytes`` encoded on their own from ``text[start:]``; the bytes and the end."""
    end = start + 4 * ((n_bytes + 2) // 3)
    return base64.b64decode(text[start:end])[:n_bytes], end


def _b64_header_then_blocks(text: bytes, header: str, compressed: bool) -> bytes:
    """A base64 binary array. VTK encodes the size header on its own (then it ends in '='
    padding) or, in some writers, together with the data."""
    size = np.dtype(header).itemsize
    first_len = 4 * ((size + 2) // 3)
    separate = size % 3 != 0 and text[first_len - 1:first_len] == b"="
    if not compressed:
        length = int(np.frombuffer(base64.b64decode(text[:first_len] if separate else text[:4 * ((size + 5) // 3)])[:size],
                                   dtype=header)[0])
        if separate:
            return _b64(text, first_len, length)[0]
        return base64.b64decode(text[: 4 * ((size + length + 2) // 3)])[size:size + length]
    head0 = base64.b64decode(text[:first_len] if separate else text[:4 * ((size + 5) // 3)])[:size]
    n_blocks = int(np.frombuffer(head0, dtype=header)[0])
    head_bytes = size * (3 + n_blocks)
    if separate or True:  # compressed arrays always encode their header on its own
        head, pos = _b64(text, 0, head_bytes)
        sizes = np.frombuffer(head[size * 3:head_bytes], dtype=header).astype(np.int64)
        body = base64.b64decode(text[pos: pos + 4 * ((int(sizes.sum()) + 2) // 3)])
    out, at = [], 0
    for length in sizes:  # one step per zlib block, a handful per array
        out.append(zlib.decompress(body[at:at + length]))
        at += length
    return b"".join(out)


def _xml_array(node, context) -> np.ndarray:
    header, compressed, appended, encoding, order = context
    kind = _XML_TYPES.get(node.get("type", ""))
    if kind is None:
        raise FaceError(f"unknown DataArray type {node.get('type')!r}")
    dtype = np.dtype(("<" if order == "LittleEndian" else ">") + kind)
    form = node.get("format", "ascii")
    if form == "ascii":
        text = (node.text or "").split()
        try:
            return np.array(text, dtype=np.float64 if kind[0] == "f" else np.int64)
        except ValueError as exc:
            raise FaceError(f"a number could not be read ({exc})") from None
    if form == "binary":
        raw = _b64_header_then_blocks((node.text or "").strip().encode(), header, compressed)
    elif form == "appended":
        offset = int(node.get("offset", "0"))
        if encoding == "base64":
            raw = _b64_header_then_blocks(appended.strip()[offset:], header, compressed)
        else:
            raw = _decode_block(appended[offset:], header, compressed)
    else:
        raise FaceError(f"unknown DataArray format {form!r}")
    return np.frombuffer(raw, dtype=dtype).astype(kind)
