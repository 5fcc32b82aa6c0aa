"""OBJ reading and writing that keeps the file's vertex numbering, and an exact PLY writer.

trimesh splits vertices at UV seams and reorders them; vertex numbers are how designers
select and how same-topology expression shapes line up, so OBJ gets its own reader.
Parsing is vectorised over the file's bytes: numpy finds the lines and counts their numbers,
and numpy's C readers parse them; no Python object per line or number.
"""
from __future__ import annotations

import io
import re
import warnings

import numpy as np

from ..errors import FaceError

_SLASH_PARTS = re.compile(rb"/[^\s]*")
_NEWLINE, _CR, _TAB, _SPACE, _SLASH = 10, 13, 9, 32, 47
# bytes per vectorised pass: the per-byte temporaries of a pass stay a few times this size,
# so the peak memory is the file plus the parsed arrays
CHUNK = 1 << 22


def _line_bounds(buf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(L,) start and (L,) end (exclusive, before the newline) of every line of ``buf``."""
    kind = np.int32 if len(buf) < 2 ** 31 - 1 else np.int64  # half the memory for any usual file
    newlines = np.concatenate([(np.flatnonzero(buf[a:a + CHUNK] == _NEWLINE) + a).astype(kind)
                               for a in range(0, len(buf), CHUNK)] or [np.zeros(0, kind)])
    starts = np.empty(len(newlines) + 1, kind)
    starts[0] = 0
    np.add(newlines, 1, out=starts[1:])
    ends = np.empty(len(newlines) + 1, kind)
    ends[:-1] = newlines
    ends[-1] = len(buf)
    return starts, ends


def _keyword_lines(buf: np.ndarray, starts: np.ndarray, ends: np.ndarray, keyword: bytes) -> np.ndarray:
    """Indices of the lines that start with ``keyword`` (one letter) and a space or tab."""
    last = len(buf) - 1
    first = buf[np.minimum(starts, last)]
    second = buf[np.minimum(starts + 1, last)]
    found = (ends - starts >= 2) & (first == keyword[0]) & ((second == _SPACE) | (second == _TAB))
    return np.flatnonzero(found).astype(starts.dtype)


def _ragged_numbers(buf: np.ndarray, starts, ends, lines, dtype, what: str):
    """The whitespace-separated numbers after the keyword of each of ``lines``, in file order:
    (flat values, starts, counts), the line's numbers being flat[start:start + count].

    Works over the file's bytes in passes of about CHUNK bytes: a pass copies its span, blanks
    the keywords, the lines of other kinds and anything after a '/' in a token (OBJ's
    v/vt/vn corners), counts the tokens of each line and parses them all with one C call.
    """
    values, counts = [], []
    window = starts[lines] // CHUNK  # a pass takes the lines that start in one CHUNK of the file
    group_starts = np.r_[0, np.flatnonzero(np.diff(window)) + 1]
    for g0, g1 in zip(group_starts.tolist(), np.r_[group_starts[1:], len(lines)].tolist()):
        chosen = lines[g0:g1]
        lo, hi = int(starts[chosen[0]]), int(ends[chosen[-1]])
        # one blank past the end, so that the last line's newline is never needed
        text = np.empty(hi - lo + 1, np.uint8)
        text[:-1] = buf[lo:hi]
        text[-1] = _SPACE
        line_starts, line_ends = starts[chosen] - lo, ends[chosen] - lo
        if chosen[-1] - chosen[0] != len(chosen) - 1:
            # other lines in between: blank them, keeping one newline per chosen line
            keep = np.zeros(len(text) + 2, dtype=np.int8)
            keep[line_starts] += 1
            keep[line_ends + 1] -= 1
            text[np.cumsum(keep[:len(text)], dtype=np.int8) == 0] = _SPACE
        text[line_starts] = _SPACE  # the keyword
        text[text == _CR] = _SPACE
        if what == "face" and (text == _SLASH).any():
            text = np.frombuffer(_SLASH_PARTS.sub(b"", text.tobytes()), np.uint8).copy()  # ends in the blank
            # the line bounds moved: find them again from the newlines
            bounds = np.flatnonzero(text == _NEWLINE)
            line_starts = np.r_[0, bounds + 1]
        blank = (text == _SPACE) | (text == _TAB) | (text == _NEWLINE)
        token_starts = np.flatnonzero(~blank & np.r_[True, blank[:-1]])
        counts.append(np.diff(np.searchsorted(token_starts, np.r_[line_starts, len(text)])))
        text.flags.writeable = False
        try:
            parsed = np.fromstring(text, dtype=dtype, sep=" ")
        except ValueError:
            parsed = None
        if parsed is None or len(parsed) != len(token_starts):
            raise FaceError(f"bad {what} line in OBJ: {_first_bad_token(text, dtype)!r} is not a number")
        values.append(parsed)
    flat = np.concatenate(values)
    counts = np.concatenate(counts) if counts else np.zeros(0, np.int64)
    return flat, np.cumsum(counts) - counts, counts


def block_numbers(block: bytes, dtype, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The whitespace-separated numbers of each line of ``block``, lines without a keyword:
    (flat values, starts, counts), as ``_ragged_numbers`` gives them for keyword lines."""
    data = b" " + block.replace(b"\n", b"\n ")  # a blank where the keyword would be
    buf = np.frombuffer(data, np.uint8)
    starts, ends = _line_bounds(buf)
    return _ragged_numbers(buf, starts, ends, np.arange(len(starts)), dtype, what)


def fan_polygons(flat: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fan each k-gon, corners ``flat[start:start + count]``, into k-2 triangles (v0, vj, vj+1):
    (T,) int64 polygon of each triangle and (T, 3) its corners."""
    tri_per_poly = np.maximum(np.asarray(counts, dtype=np.int64) - 2, 0)
    poly = np.repeat(np.arange(len(tri_per_poly)), tri_per_poly)
    first_tri = np.cumsum(tri_per_poly) - tri_per_poly
    j = np.arange(len(poly)) - first_tri[poly] + 1
    base = np.asarray(starts)[poly]
    return poly, np.stack([flat[base], flat[base + j], flat[base + j + 1]], axis=1)


def _first_bad_token(text: np.ndarray, dtype) -> str:
    """The first token of ``text`` that does not read as a number (for the error message)."""
    for token in text.tobytes().split():
        try:
            int(token) if dtype is np.int64 else float(token)
        except ValueError:
            return token.decode("latin-1")
    return "?"


def _arrow_table(data: bytes, lo: int, hi: int, n: int, k: int, dtype) -> np.ndarray | None:
    """(n, k) the numbers after the keyword of the n lines in ``data[lo:hi]``, read by Arrow's CSV
    reader (C++, correctly rounded floats, both cores), or None when the block is not one
    keyword and k numbers a line, each after a single space: the caller reads it otherwise.

    numpy's text reader takes about 0.7 us a float; Arrow is several times faster, with the
    same bits (both round correctly).
    """
    import pyarrow as pa   # here: its import is only worth it for a large file
    from pyarrow import csv

    names = [f"c{i}" for i in range(k + 1)]
    kind = pa.float64() if dtype is np.float64 else pa.int64()
    out = np.empty((n, k), dtype=dtype)
    rows = 0
    try:
        # batch by batch into ``out``: the whole table at once would add its size to the peak
        reader = csv.open_csv(
            pa.py_buffer(memoryview(data)[lo:hi]),
            read_options=csv.ReadOptions(column_names=names, block_size=1 << 21),
            parse_options=csv.ParseOptions(delimiter=" ", quote_char=False, double_quote=False, escape_char=False),
            convert_options=csv.ConvertOptions(column_types={n: kind for n in names[1:]}, include_columns=names[1:],
                                               strings_can_be_null=False, quoted_strings_can_be_null=False))
        for batch in reader:
            if any(column.null_count for column in batch.columns):
                return None
            if rows + batch.num_rows > n:
                return None
            for i, column in enumerate(batch.columns):
                out[rows:rows + batch.num_rows, i] = column.to_numpy()
            rows += batch.num_rows
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return None   # a tab, two spaces, a trailing blank, another count or a token it refuses
    return out if rows == n else None


def _uniform_rows(data: bytes, starts, ends, lines, dtype) -> np.ndarray | None:
    """(L, k) the numbers of ``lines`` read by a C reader when they are one run of lines and
    the first has k numbers; None when that does not apply (other lines between, fewer numbers
    on a later line, a '/' in a face corner, a token the reader refuses): the general path
    reads them."""
    if lines[-1] - lines[0] != len(lines) - 1:
        return None
    lo, hi = int(starts[lines[0]]), int(ends[lines[-1]])
    first = data[lo + 1:ends[lines[0]]]
    k = len(first.split())
    if k < 3 or b"/" in first:
        return None
    if hi - lo > CHUNK:   # a large block: Arrow (faces with a '/' later are refused by the int64 type)
        return _arrow_table(data, lo, hi, len(lines), k, dtype)
    if dtype is not np.float64:
        return None   # numpy's reader would drop a face's extra corners; vertices only need 3 (or 6)
    stream = io.BytesIO(data)  # shares the bytes: no copy
    stream.seek(lo)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return np.loadtxt(stream, dtype=dtype, comments=None, usecols=range(1, k + 1),
                              max_rows=len(lines), ndmin=2)
    except (ValueError, UserWarning):
        return None


def _line_numbers(data: bytes, buf: np.ndarray, starts, ends, lines, dtype, what: str):
    """(flat values, starts, counts) of ``lines`` as ``_ragged_numbers`` gives them, through a C
    reader when the lines are uniform (``_uniform_rows``)."""
    table = _uniform_rows(data, starts, ends, lines, dtype)
    if table is None:
        return _ragged_numbers(buf, starts, ends, lines, dtype, what)
    k = table.shape[1]
    return table.reshape(-1), np.arange(len(table)) * k, np.full(len(table), k)


def _vertices(data: bytes, buf: np.ndarray, starts, ends, vlines) -> tuple[np.ndarray, np.ndarray | None]:
    """(V, 3) points and (V, 3) colours or None of the ``v`` lines (see ``read_obj``); the
    parsed table is dropped before the faces are read."""
    flat, vstarts, counts = _line_numbers(data, buf, starts, ends, vlines, np.float64, "vertex")
    if counts.min() < 3:
        bad = int(np.flatnonzero(counts < 3)[0])
        raise FaceError(f"OBJ vertex {bad + 1} has {counts[bad]} coordinates, needs 3")
    uniform = counts.min() == counts.max()
    points = flat.reshape(-1, counts[0])[:, :3].copy() if uniform else flat[vstarts[:, None] + np.arange(3)]
    colors = None
    if counts.min() >= 6:
        colors = flat.reshape(-1, counts[0])[:, 3:6].copy() if uniform else flat[vstarts[:, None] + np.arange(3, 6)]
        if colors.max() > 1.0:  # some exporters write 0..255
            colors = colors / 255.0
        colors = np.clip(colors, 0.0, 1.0)
    return points, colors


def read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Parse OBJ bytes.

    Returns
    -------
    points : (V, 3) float64, in file order
    colors : (V, 3) float64 in [0, 1] when every ``v`` line carries r g b, else None
    faces : (F, 3) int64, polygons fanned into triangles, 0-based
    """
    buf = np.frombuffer(data, np.uint8)
    if not len(buf):
        raise FaceError("OBJ file has no vertices ('v' lines)")
    starts, ends = _line_bounds(buf)
    vlines = _keyword_lines(buf, starts, ends, b"v")
    if not len(vlines):
        raise FaceError("OBJ file has no vertices ('v' lines)")
    points, colors = _vertices(data, buf, starts, ends, vlines)
    del vlines
    flines = _keyword_lines(buf, starts, ends, b"f")
    if not len(flines):
        raise FaceError("OBJ file has no faces ('f' lines)")
    flat, fstarts, counts = _line_numbers(data, buf, starts, ends, flines, np.int64, "face")
    del starts, ends, flines
    if counts.min() < 3:
        bad = int(np.flatnonzero(counts < 3)[0])
        raise FaceError(f"OBJ face {bad + 1} has {counts[bad]} vertices, needs at least 3")
    n = len(points)
    flat -= 1  # 1-based; negative = relative to the end (in place: the index arrays are large)
    flat[flat < -1] += n + 1
    if counts.min() == counts.max() == 3:  # triangles only
        return points, colors, flat.reshape(-1, 3)
    faces = fan_polygons(flat, fstarts, counts)[1]
    return points, colors, faces


def write_obj(points: np.ndarray, faces: np.ndarray, colors: np.ndarray | None, name: str = "") -> bytes:
    """OBJ bytes with ``v x y z [r g b]`` and 1-based triangle ``f`` lines."""
    header = "# Human Factory\n" + (f"o {name}\n" if name else "")
    if colors is not None:
        vert = np.hstack([points, colors])
        vtext = ("v %.17g %.17g %.17g %.17g %.17g %.17g\n" * len(vert)) % tuple(vert.ravel())
    else:
        vtext = ("v %.17g %.17g %.17g\n" * len(points)) % tuple(points.ravel())
    ftext = ("f %d %d %d\n" * len(faces)) % tuple((faces + 1).ravel())
    return (header + vtext + ftext).encode()


def write_ply(points: np.ndarray, faces: np.ndarray, colors: np.ndarray) -> bytes:
    """Binary PLY with double-precision coordinates (exact round trip) and 8-bit colours."""
    vertex = np.empty(len(points), dtype=[("x", "<f8"), ("y", "<f8"), ("z", "<f8"),
                                          ("red", "u1"), ("green", "u1"), ("blue", "u1")])
    vertex["x"], vertex["y"], vertex["z"] = points.T
    rgb = np.round(np.clip(colors, 0, 1) * 255).astype(np.uint8)
    vertex["red"], vertex["green"], vertex["blue"] = rgb.T
    face = np.empty(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face["n"] = 3
    face["v"] = faces
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment Human Factory\n"
        f"element vertex {len(points)}\nproperty double x\nproperty double y\nproperty double z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    return header.encode() + vertex.tobytes() + face.tobytes()
