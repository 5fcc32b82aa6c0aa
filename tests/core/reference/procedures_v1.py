"""The compiled rig's evaluation (``CompiledRig.apply``) as it stood before the frame plan of
issue 17, kept verbatim (a function of the compiled rig instead of its method): the tests run it
on the current ``CompiledRig`` (so detected lid contours, shape targets and later changes to the
rig's precomputation count) and compare with the planned evaluation."""
from __future__ import annotations

import math

import numpy as np

from scipy import sparse

from facecore._rows import add_vector, matrix_times, times_matrix
from facecore.animation.arkit import ALSO_GEOMETRIC, target_weights
from facecore.animation.procedures import (AMA_PROCEDURES, basic_parameters, check_values, compiled_rig,
                                           parameter_ranges)
from facecore.animation.rig import SIDES


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about the unit ``axis`` (right-handed)."""
    x, y, z = (float(a) for a in axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1 - c
    # c I + s [k]x + (1 - c) k k^T, entry by entry: a frame builds seven of these, and numpy's
    # small-array calls cost more than the arithmetic
    return np.array([[c + t * (x * x), t * (x * y) - s * z, t * (x * z) + s * y],
                     [t * (y * x) + s * z, c + t * (y * y), t * (y * z) - s * x],
                     [t * (z * x) - s * y, t * (z * y) + s * x, c + t * (z * z)]])


def _turned(rows: np.ndarray, matrix: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(K, 3) rows turned by ``matrix`` about ``centre``: one BLAS product and a blocked add
    (a column-by-column product makes a dozen passes over the rows)."""
    out = times_matrix(rows, np.ascontiguousarray(matrix.T))   # a transposed view is 3x slower
    return add_vector(out, centre - matrix @ centre, out=out)


# rows per block of the head's turn: the product of 8192 rows still runs on one OpenBLAS thread,
# and half as many blocks as PRODUCT_ROWS's cost a fifth less on a whole head
HEAD_ROWS = 8192


def _turn_in_place(rows: np.ndarray, matrix: np.ndarray, centre: np.ndarray) -> None:
    """(K, 3) C-contiguous ``rows`` turned by ``matrix`` about ``centre``, in place, block by block: the same
    products as ``_turned`` without a second (K, 3) array (its page faults cost as much as the
    products on a whole head)."""
    shift = centre - matrix @ centre
    transposed = np.ascontiguousarray(matrix.T)   # numpy multiplies by a transposed view 3x slower
    work = np.empty((min(HEAD_ROWS, len(rows)), 3))
    # the shift added to the whole block as one flat run (a (3,) vector broadcast over rows of
    # 3 runs several times slower)
    tiled = np.tile(shift, len(work))
    for a in range(0, len(rows), HEAD_ROWS):
        block = rows[a:a + HEAD_ROWS]
        turned = work[:len(block)]
        np.matmul(block, transposed, out=turned)
        np.add(turned.reshape(-1), tiled[:3 * len(block)], out=block.reshape(-1))


def _cross_matrix(axis: np.ndarray) -> np.ndarray:
    """(3, 3) [k]x: [k]x @ r = k x r."""
    return np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])


def _rodrigues_terms(r: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The parts of a turn of (3, K) offsets ``r`` about the unit ``axis`` (Rodrigues):
    R(phi) r = along + cos(phi) ortho + sin(phi) cross, with along = k (k . r), ortho = r - along
    and cross = k x r, each (3, K). Coordinates as rows keep every product a long contiguous loop."""
    along = matrix_times(axis[:, None] * axis, r)
    return along, r - along, matrix_times(_cross_matrix(axis), r)


# sin x = sum_k (-1)^k x^(2k+1) / (2k+1)!, to x^21: for |x| <= 1.5 the first term left out is
# below 5e-19, under the rounding of the sum
_SIN_SERIES = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(11))
_SERIES_LIMIT = 1.5


def _sin_cos(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K,) sin and cos of ``angles`` (K,) radians. Up to 1.5 rad (every turn of the rig at
    its basic parameters) sin is its Taylor series by Horner's rule and cos = sqrt(1 - sin^2)
    (cos > 0 there): two dozen vectorised multiply-adds cost a tenth of numpy's sin and cos
    per row on this workload, and agree with them to a few 1e-16. Beyond, numpy's."""
    x2 = angles * angles
    if not len(angles) or float(x2.max()) > _SERIES_LIMIT ** 2:
        return np.sin(angles), np.cos(angles)
    s = x2 * _SIN_SERIES[-1]
    for c in _SIN_SERIES[-2:0:-1]:
        s += c
        s *= x2
    s += 1.0
    s *= angles
    c = np.multiply(s, s, out=x2)
    np.subtract(1.0, c, out=c)
    return s, np.sqrt(c, out=c)


def _combine(base: np.ndarray, ortho: np.ndarray, cross: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(3, K) base + cos(angles) ortho + sin(angles) cross."""
    sin, cos = _sin_cos(angles)
    out = ortho * cos
    out += base
    out += cross * sin
    return out


def _turn_rows(rows: np.ndarray, centre: np.ndarray, axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(3, K): (K, 3) ``rows`` turned about the axis through ``centre`` by per-row ``angles`` (K,)."""
    r = rows.T - centre[:, None]
    along, ortho, cross = _rodrigues_terms(r, axis)
    along += centre[:, None]
    return _combine(along, ortho, cross, angles)


def _rotate_rows(points: np.ndarray, idx: np.ndarray, centre: np.ndarray, axis: np.ndarray, angles: np.ndarray,
                 flat: np.ndarray | None = None):
    """Turn points[idx] about the axis through ``centre`` by per-row ``angles`` (K,) (Rodrigues),
    in place; ``flat`` = ``_flat_by_coordinate(idx)`` when known."""
    turned = _turn_rows(np.take(points, idx, axis=0), centre, axis, angles)
    _put_coordinates(points, _flat_by_coordinate(idx) if flat is None else flat, turned)


def _put_coordinates(points: np.ndarray, flat: np.ndarray, coordinates: np.ndarray) -> None:
    """points (V, 3): the rows ``flat`` (3, K) (``_flat_by_coordinate``) set to ``coordinates``
    (3, K), one coordinate at a time: flat fancy assignments run several times faster than a row
    assignment, and this way the (3, K) values need no transposed copy."""
    target = points.reshape(-1)
    for j in range(3):
        target[flat[j]] = coordinates[j]


def _axis_angle(matrix: np.ndarray) -> tuple[np.ndarray, float]:
    angle = float(np.arccos(np.clip((np.trace(matrix) - 1) / 2, -1, 1)))
    if angle < 1e-12:
        return np.array([1.0, 0, 0]), 0.0
    axis = np.array([matrix[2, 1] - matrix[1, 2], matrix[0, 2] - matrix[2, 0], matrix[1, 0] - matrix[0, 1]])
    return axis / np.linalg.norm(axis), angle


def _flat(indices: np.ndarray) -> np.ndarray:
    """(3K,) the coordinates of rows ``indices`` in a flattened (V, 3) array."""
    return (3 * indices[:, None] + np.arange(3)).ravel()


def _flat_by_coordinate(indices: np.ndarray) -> np.ndarray:
    """(3, K) the x, y and z coordinates of rows ``indices`` in a flattened (V, 3) array."""
    return 3 * indices[None, :] + np.arange(3)[:, None]


class _FieldSum:
    """Displacement fields added in one sparse product: delta = M @ c over the rows any field
    moves, M (3S, C) holding each field's (K, 3) unit displacement as a column, c the frame's
    coefficients. ``column`` maps a field's name to its column."""

    def __init__(self, fields: list, n_vertices: int):
        self.column = {name: j for j, (name, _, _) in enumerate(fields)}
        support = np.unique(np.concatenate([idx for _, idx, _ in fields])) if fields else np.zeros(0, np.int64)
        rows, cols, vals = [], [], []
        for j, (_, idx, unit) in enumerate(fields):
            rows.append(_flat(np.searchsorted(support, idx)))
            cols.append(np.full(3 * len(idx), j))
            vals.append(np.asarray(unit, dtype=np.float64).ravel())
        self.matrix = sparse.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))) if fields else
            (np.zeros(0), (np.zeros(0, np.int64), np.zeros(0, np.int64))), shape=(3 * len(support), len(fields)))
        self.matrix.eliminate_zeros()
        self.flat = _flat(support)

    def add_to(self, out: np.ndarray, coefficients: np.ndarray) -> None:
        """out (V, 3) += the fields scaled by ``coefficients`` (C,), in place."""
        if coefficients.any():
            out.reshape(-1)[self.flat] += self.matrix @ coefficients


class _Old:
    """What the old evaluation read from the compiled rig and the plan no longer keeps there: the
    translations as two _FieldSum, and the flat indices of the eyeballs and the head."""

    def __init__(self, rig):
        self.early, self.late = _FieldSum(rig.early_fields, rig.n), _FieldSum(rig.late_fields, rig.n)
        for r in rig.regions.values():
            if not hasattr(r, "flat"):
                r.flat, r.flat_full = _flat(r.indices), _flat(r.full)
                r.flat_part = _flat_by_coordinate(r.part)
                if r.mostly:
                    r.flat_outside = _flat(r.outside)


_OLD: dict = {}


def apply(rig, values: dict, basics: dict) -> np.ndarray:
    """(V, 3) float64 points of the rig at ``values`` {parameter: value} (the facial
    parameters, mostly 0..1), with ``basics`` {name: mm or degrees} scaling each procedure:
    the rest points plus the procedures' displacements, the early ones before the jaw and
    lid rotations and the late ones after."""
    if id(rig) not in _OLD:
        _OLD[id(rig)] = (rig, _Old(rig))
    old = _OLD[id(rig)][1]
    out = np.array(rig.rest, dtype=np.float64, copy=True)
    value = values.get
    targets = rig.targets

    early, late = np.zeros(len(old.early.column)), np.zeros(len(old.late.column))

    def field(name, amount):  # sets the field's coefficient in its sum
        entry = rig.fields.get(name)
        if entry is not None and amount:
            group = old.early if name in old.early.column else old.late
            (early if group is old.early else late)[group.column[name]] = amount * basics[entry[2]]

    def add_target(name, amount):
        if amount:
            rows, delta = targets[name]
            out[rows] += amount * delta

    def target(name, amount) -> bool:
        """Apply the procedure as its target(s); False when it keeps (also) its geometric form."""
        if name in targets:
            add_target(name, amount)
            return True
        weights = target_weights(name, amount, targets, basics, values)
        if weights is None:
            return False
        for shape, weight in weights:
            add_target(shape, weight)
        return name not in ALSO_GEOMETRIC

    jaw = value("VERTICAL_JAW", 0.0)
    if not target("VERTICAL_JAW", jaw) and jaw and rig.jaw is not None:
        flat, along, ortho, cross, weights = rig.jaw
        _put_coordinates(out, flat, _combine(along, ortho, cross, weights * (jaw * np.radians(basics["JAW_MAX"]))))
    if rig.closing:   # the gap the jaw left, measured before either lip moves
        opened = out[rig.marks["lower_lip"]] - out[rig.marks["upper_lip"]]
    for name, region, sign in (("CLOSE_UPPER_LIP", "upper_lip", 1.0), ("CLOSE_LOWER_LIP", "lower_lip", -1.0)):
        amount = value(name, 0.0)
        if target(name, amount) or not amount or region not in rig.closing:
            continue
        for j in range(3):
            early[old.early.column[name, j]] = amount * opened[j]
    amount = value("COMPRESSED_LIP", 0.0)
    if not target("COMPRESSED_LIP", amount):
        field("COMPRESSED_LIP.upper_lip", amount)
        field("COMPRESSED_LIP.lower_lip", amount)
    amount = value("MOUTH_BEAK", 0.0)
    if not target("MOUTH_BEAK", amount):
        field("MOUTH_BEAK.push", amount)
        field("MOUTH_BEAK.pucker", amount)
    for name in ("LEFT_LIP_RAISER", "RIGHT_LIP_RAISER", "LEFT_ZYGOMATIC", "RIGHT_ZYGOMATIC",
                 "LEFT_RISORIUS", "RIGHT_RISORIUS", "LEFT_DEPRESSOR", "RIGHT_DEPRESSOR"):
        amount = value(name, 0.0)
        if not target(name, amount):
            field(name, amount)
            field(name + ".cheek", amount)
    old.early.add_to(out, early)
    x_axis = np.array([1.0, 0.0, 0.0])
    for tag, _ in SIDES:
        name = f"{tag.upper()}_EYELID"
        amount = value(name, 0.0)
        lids = rig.lids[tag]
        if target(name, amount) or not amount or lids is None:
            continue
        open_wide = np.radians(basics["EYELID_OPEN_MAX"])
        for part, sign in (("upper", 1.0), ("lower", -1.0)):
            idx, closing, weights, flat = lids[part]
            angles = amount * closing if amount > 0 else amount * weights * open_wide * (1.0 if part == "upper" else 0.4)
            _rotate_rows(out, idx, lids["centre"], x_axis, sign * angles, flat)
        if amount > 0 and lids["lift"] is not None:   # the margins meet, over the eyeball
            rows, stretch, flat = lids["lift"]
            c = lids["centre"]
            moved = np.take(out, rows, axis=0)
            moved[:, 1:] += (moved[:, 1:] - c[1:]) * (amount * stretch)[:, None]
            out.reshape(-1)[flat] = moved.ravel()
    for tag, _ in SIDES:
        h_name, v_name = f"MOVE_{tag.upper()}_EYE_HORIZONTAL", f"MOVE_{tag.upper()}_EYE_VERTICAL"
        h, vv = value(h_name, 0.0), value(v_name, 0.0)
        h = 0.0 if target(h_name, h) else h
        vv = 0.0 if target(v_name, vv) else vv
        ball = rig.regions.get(f"{tag}_eyeball")
        if (h or vv) and ball is not None and tag in rig.eye_centre:
            turn = (rotation_matrix([0, 1, 0], np.radians(h * basics["H_MAX"]))
                    @ rotation_matrix([1, 0, 0], -np.radians(vv * basics["V_MAX"])))
            out.reshape(-1)[ball.flat] = _turned(np.take(out, ball.indices, axis=0), turn,
                                                 rig.eye_centre[tag]).ravel()
    for tag, _ in SIDES:
        name = f"MOVE_{tag.upper()}_EYEBROW"
        amount = value(name, 0.0)
        if not target(name, amount):
            field(name, amount)
    old.late.add_to(out, late)
    for name in targets:
        if name not in AMA_PROCEDURES:
            target(name, value(name, 0.0))
    # the head turns last; a head parameter given as a target is that target instead
    nod, turn_, roll = (0.0 if target(name, value(name, 0.0)) else value(name, 0.0)
                        for name in ("HEAD_NOD", "HEAD_TURN", "HEAD_ROLL"))
    head = rig.regions.get("head")
    if (nod or turn_ or roll) and head is not None:
        turn = (rotation_matrix([0, 0, 1], -np.radians(roll * basics["ROLL_MAX"]))
                @ rotation_matrix([0, 1, 0], np.radians(turn_ * basics["TURN_MAX"]))
                @ rotation_matrix([1, 0, 0], np.radians(nod * basics["NOD_MAX"])))
        c = rig.pivot
        part = np.take(out, head.part, axis=0)
        if head.mostly:
            outside = np.take(out, head.outside, axis=0)
            _turn_in_place(out, turn, c)
            out.reshape(-1)[head.flat_outside] = outside.ravel()
        else:
            out.reshape(-1)[head.flat_full] = _turned(np.take(out, head.full, axis=0), turn, c).ravel()
        if len(head.part):
            axis, angle = _axis_angle(turn)
            _put_coordinates(out, head.flat_part, _turn_rows(part, c, axis, head.part_w * angle))
    return out


def apply_parameters(actor, values, clamp: bool = False) -> np.ndarray:
    """The old evaluation of ``fc.apply_parameters``, on the actor's current compiled rig."""
    clean = check_values(values, parameter_ranges(actor), clamp)
    return apply(compiled_rig(actor), clean, basic_parameters(actor))
