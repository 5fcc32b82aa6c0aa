"""File names made from user text (actor names): never a path, never an escape.

An actor may be called ``../../ESCAPED`` or ``/etc/passwd`` in a project: the project keeps
the name as typed, and whatever builds a file name from it goes through ``safe_stem``.
"""
from __future__ import annotations

import re
import unicodedata

# separators, NUL and the characters Windows refuses; control characters are handled below
_UNSAFE = re.compile(r'[/\\:*?"<>|\x00]')
_RESERVED = {"CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(1, 10)), *(f"LPT{i}" for i in range(1, 10))}
MAX_STEM = 100


def safe_stem(name: str, fallback: str = "actor") -> str:
    """A file name component for ``name``: no separators, no leading dot, no control characters.

    Separators become ``_`` and leading dots are dropped, so the result is one component that
    is neither ``.`` nor ``..`` nor hidden: ``"../../ESCAPED"`` -> ``"_.._ESCAPED"``,
    ``"/etc/passwd"`` -> ``"_etc_passwd"``. A result with nothing left but ``_`` and ``.``
    becomes ``fallback``. At most MAX_STEM characters.
    """
    text = unicodedata.normalize("NFC", str(name))
    text = "".join("_" if unicodedata.category(c).startswith("C") else c for c in text)
    text = _UNSAFE.sub("_", text).strip().lstrip(".").rstrip(". ")
    text = text[:MAX_STEM].rstrip(". ")
    if not text or set(text) <= {"_", "."}:
        text = fallback
    if text.split(".")[0].upper() in _RESERVED:
        text = "_" + text
    return text
