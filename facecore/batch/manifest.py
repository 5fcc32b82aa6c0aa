"""The manifest of a batch: one JSON line per finished item, in the outputs folder.

A line is written (and fsynced) by the client only after every output of the item was renamed
into place, so a line means "this item is complete". A record holds the item's id, the
checksum of its inputs and spec entry, its status ("done" or "failed"), its time, its outputs
(paths relative to the outputs folder) and its figures (fit errors ...). Lines are only ever
appended: a crash mid-line leaves a torn last line, which ``read`` skips. The last record of
an id wins, so a redone item supersedes its older line; ``compact`` rewrites the file with one
line per id (atomically).
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..files.atomic import atomic_write

NAME = "manifest.jsonl"


def file_checksum(path, chunk: int = 1 << 20) -> str:
    """sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while block := handle.read(chunk):
            digest.update(block)
    return digest.hexdigest()


def item_checksum(kind: str, params: dict, input_checksums: dict) -> str:
    """sha256 of the job kind, the item's spec entry (its parameters: every setting the item
    depends on) and its inputs' checksums: a change to any of them, and only those, redoes it."""
    blob = json.dumps({"kind": kind, "params": params, "inputs": input_checksums}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


class Manifest:
    """The records of ``folder / manifest.jsonl``: ``records`` {id: last record}."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.path = self.folder / NAME
        self.records: dict[str, dict] = {}
        self.torn = 0
        if self.path.exists():
            self._read()

    def _read(self) -> None:
        for line in self.path.read_bytes().split(b"\n"):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
                self.records[record["id"]] = record
            except (ValueError, KeyError, TypeError):
                self.torn += 1       # a line cut short by a crash: that item is not done

    def is_done(self, item_id: str, checksum: str) -> bool:
        """Whether the item finished with this checksum and its outputs are all there."""
        record = self.records.get(item_id)
        return (record is not None and record.get("status") == "done" and record.get("checksum") == checksum
                and all((self.folder / p).exists() for p in record.get("outputs", ())))

    def add(self, record: dict) -> None:
        """Append one record (fsynced before returning)."""
        line = json.dumps(record, sort_keys=True, separators=(",", ":")).encode() + b"\n"
        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.path, "ab") as handle:
            if handle.tell() and not self._ends_with_newline():
                handle.write(b"\n")     # a torn line from a crash stays on its own line
            handle.write(line)
            handle.flush()
            os.fsync(handle.fileno())
        self.records[record["id"]] = record

    def _ends_with_newline(self) -> bool:
        with open(self.path, "rb") as handle:
            handle.seek(-1, os.SEEK_END)
            return handle.read(1) == b"\n"

    def compact(self) -> None:
        """Rewrite the file with the last record of each id, in id order (atomic)."""
        if not self.records:
            return
        data = b"".join(json.dumps(self.records[k], sort_keys=True, separators=(",", ":")).encode() + b"\n"
                        for k in sorted(self.records))
        atomic_write(self.path, data)
