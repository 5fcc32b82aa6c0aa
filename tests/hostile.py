"""Forged project files for the bad-input corpus: what an attacker can write.

The checksum at the end of a project only detects accidents (anyone can compute it), so
every forgery here carries a valid one and must be refused by the loader's own checks.
"""
from __future__ import annotations

import copy
import hashlib
import io
import json
import zipfile

import numpy as np

import facecore as fc
from facecore.files import project as proj


def npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=True)
    return buffer.getvalue()


def npy_header(shape, descr: str = "<f8", fortran: bool = False) -> bytes:
    """A version 1.0 .npy header alone: a claim about data that need not follow."""
    header = repr({"descr": descr, "fortran_order": fortran, "shape": tuple(shape)}).encode()
    pad = 64 - (10 + len(header) + 1) % 64
    header += b" " * pad + b"\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header


def with_checksum(body_zip: bytes) -> bytes:
    """A zip whose comment is the project checksum of everything before it."""
    data = bytearray(body_zip)
    body = bytes(data[:-proj._DIGEST_LENGTH])
    data[-proj._DIGEST_LENGTH:] = proj._DIGEST_TAG + hashlib.sha256(body).hexdigest().encode()
    return bytes(data)


def build(meta, members: dict, methods: dict | None = None, flags: dict | None = None,
          meta_text: bytes | None = None) -> bytes:
    """A project archive: ``meta`` as project.json (or raw ``meta_text``), ``members`` name ->
    bytes, ``methods`` name -> zip compression, ``flags`` name -> extra flag bits."""
    methods, flags = methods or {}, flags or {}
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        entries = {"project.json": meta_text if meta_text is not None else json.dumps(meta).encode(), **members}
        for name, payload in entries.items():
            info = zipfile.ZipInfo(name)
            info.compress_type = methods.get(name, zipfile.ZIP_DEFLATED)
            info.flag_bits |= flags.get(name, 0)
            archive.writestr(info, payload)
        archive.comment = b"\0" * proj._DIGEST_LENGTH
    data = bytearray(buffer.getvalue())
    if flags:   # the zip module clears flag bits on write: set them in the headers themselves
        with zipfile.ZipFile(io.BytesIO(bytes(data))) as archive:
            infos = archive.infolist()
            directory = archive.start_dir
        for info in infos:
            extra = flags.get(info.filename, 0)
            data[info.header_offset + 6] |= extra & 0xFF                  # local header flags
        position = directory
        for info in infos:                                                # central directory flags
            data[position + 8] |= flags.get(info.filename, 0) & 0xFF
            position += 46 + len(info.filename.encode()) + len(info.extra) + len(info.comment)
    return with_checksum(bytes(data))


class Template:
    """A real small project taken apart: its metadata and members, to alter one thing at a time."""

    def __init__(self, actor: fc.Actor):
        data = proj.project_bytes(fc.Project([actor]))
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            self.meta = json.loads(archive.read("project.json"))
            self.members = {n: archive.read(n) for n in archive.namelist() if n != "project.json"}

    def forge(self, edit_meta=None, members: dict | None = None, drop=(), **options) -> bytes:
        meta = copy.deepcopy(self.meta)
        if edit_meta is not None:
            edit_meta(meta)
        parts = {k: b for k, b in self.members.items() if k not in drop}
        parts.update(members or {})
        return build(meta, parts, **options)

    def actor(self, meta) -> dict:
        return meta["actors"][0]


def deep_json(depth: int) -> bytes:
    return b"[" * depth + b"]" * depth
