"""The frame plan (``facecore.animation.frame_plan``) as it stood before its compiled kernel
(issue 17), in numpy, kept verbatim but for its imports: the tests build it on the current
``CompiledRig`` and compare the kernel's frames with its frames, bit for bit."""
from __future__ import annotations

import math

import numpy as np

from facecore._lazy import lazy_module
from facecore._rows import matrix_times
from facecore.animation.arkit import ALSO_GEOMETRIC, target_weights
from facecore.animation.rig import SIDES
from facecore.animation.turns import _axis_angle, _cross_matrix, _flat_by_coordinate, _sin_cos, rotation_matrix

# rows per block of the head's turn (``turns.HEAD_ROWS`` then)
HEAD_ROWS = 8192

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")
_NOTHING = np.zeros(0, dtype=np.int64)
# the procedures that are sums of translation fields, in their order, each with the fields it sets
_TRANSLATIONS = (("COMPRESSED_LIP", ("COMPRESSED_LIP.upper_lip", "COMPRESSED_LIP.lower_lip")),
                 ("MOUTH_BEAK", ("MOUTH_BEAK.push", "MOUTH_BEAK.pucker")),
                 *((name, (name, name + ".cheek")) for name in (
                     "LEFT_LIP_RAISER", "RIGHT_LIP_RAISER", "LEFT_ZYGOMATIC", "RIGHT_ZYGOMATIC",
                     "LEFT_RISORIUS", "RIGHT_RISORIUS", "LEFT_DEPRESSOR", "RIGHT_DEPRESSOR")))
_CLOSING = (("CLOSE_UPPER_LIP", "upper_lip"), ("CLOSE_LOWER_LIP", "lower_lip"))
_EYELIDS = tuple((tag, f"{tag.upper()}_EYELID") for tag, _ in SIDES)
_EYES = tuple((tag, f"MOVE_{tag.upper()}_EYE_HORIZONTAL", f"MOVE_{tag.upper()}_EYE_VERTICAL") for tag, _ in SIDES)
_BROWS = tuple(f"MOVE_{tag.upper()}_EYEBROW" for tag, _ in SIDES)
_HEAD = ("HEAD_NOD", "HEAD_TURN", "HEAD_ROLL")


class _Columns:
    """Columns of the (3, S) block, at increasing ``positions`` (K,): a slice when they are
    contiguous (its reads are views), else the positions, read by ``np.take`` and written by
    flat indices (numpy indexes a 2-D array by a slice and an array several times slower)."""

    __slots__ = ("index", "flat", "n")

    def __init__(self, positions: np.ndarray, width: int):
        positions = np.asarray(positions, dtype=np.int64)
        self.n = len(positions)
        if self.n and positions[-1] - positions[0] + 1 == self.n:
            self.index, self.flat = slice(int(positions[0]), int(positions[-1]) + 1), None
        else:
            self.index, self.flat = positions, (np.arange(3)[:, None] * width + positions).ravel()

    def get(self, block: np.ndarray) -> np.ndarray:
        """(3, K) the columns (a view for a slice)."""
        return block[:, self.index] if self.flat is None else np.take(block, self.index, axis=1)

    def set(self, block: np.ndarray, values: np.ndarray) -> None:
        """The columns := ``values`` (3, K)."""
        if self.flat is None:
            block[:, self.index] = values
        else:
            block.reshape(-1)[self.flat] = values.ravel()

    def add(self, block: np.ndarray, values: np.ndarray) -> None:
        """The columns += ``values`` (3, K)."""
        if self.flat is None:
            block[:, self.index] += values
        else:
            flat = block.reshape(-1)
            flat[self.flat] += values.ravel()


def _joined(parts: list):
    """One slice for the consecutive slices ``parts`` (slices, or ``_Columns``), each starting
    where the one before stops; else None."""
    parts = [p.index if isinstance(p, _Columns) else p for p in parts]
    if not all(isinstance(p, slice) for p in parts) or any(a.stop != b.start for a, b in zip(parts, parts[1:])):
        return None
    return slice(parts[0].start, parts[-1].stop)


class _Group:
    """The rows ``indices`` (K,) of a procedure located in the block: ``at`` (a slice or (K,)
    positions) and the permutation of the procedure's per-row data into the block's order."""

    def __init__(self, local: np.ndarray, indices: np.ndarray):
        positions = local[indices]
        self.order = np.argsort(positions, kind="stable")
        self.at = _Columns(positions[self.order], int(local.max()) + 1)

    def rows(self, data: np.ndarray) -> np.ndarray:
        """(..., K) per-row data (last axis) in the block's order, contiguous."""
        return np.ascontiguousarray(data[..., self.order])


class _Sum:
    """Displacement fields added in one sparse product: delta = M @ c on the block's columns
    that any field moves, M (3R, C) holding field j's (K, 3) unit displacement in column j,
    coordinate-major (row i * R + r), c (C,) the frame's coefficients. ``column``: field key ->
    column."""

    def __init__(self, fields: list, local: np.ndarray):
        self.column = {key: j for j, (key, _, _) in enumerate(fields)}
        positions = np.unique(np.concatenate([local[idx] for _, idx, _ in fields])) if fields else _NOTHING
        n = len(positions)
        rows, cols, vals = [_NOTHING], [_NOTHING], [np.zeros(0)]
        for j, (_, idx, unit) in enumerate(fields):
            at = np.searchsorted(positions, local[idx])
            rows.append((np.arange(3)[:, None] * n + at).ravel())
            cols.append(np.full(3 * len(idx), j))
            vals.append(np.asarray(unit, dtype=np.float64).T.ravel())
        # a row's entries stay in field order, the order the rig summed them in before
        self.matrix = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                                        shape=(3 * n, len(fields)))
        self.matrix.eliminate_zeros()
        self.at, self.n = _Columns(positions, int(local.max(initial=-1)) + 1), n

    def add_to(self, block: np.ndarray, coefficients: np.ndarray) -> None:
        """block (3, S) += the fields scaled by ``coefficients`` (C,), in place."""
        if coefficients.any():
            self.at.add(block, (self.matrix @ coefficients).reshape(3, self.n))


def _combine(base: np.ndarray, ortho: np.ndarray, cross: np.ndarray, sin: np.ndarray, cos: np.ndarray) -> np.ndarray:
    """(3, K) base + cos ortho + sin cross (Rodrigues' parts, ``turns._rodrigues_terms``)."""
    out = ortho * cos
    out += base
    out += cross * sin
    return out


def _turn_about(columns: np.ndarray, centre: np.ndarray, axis: np.ndarray, sin: np.ndarray,
                cos: np.ndarray) -> np.ndarray:
    """(3, K) ``columns`` turned about the axis through ``centre`` by per-row angles given by
    their ``sin`` and ``cos`` (K,): ``turns._turn_rows`` with the sines known."""
    r = columns - centre[:, None]
    parts = matrix_times(np.vstack([axis[:, None] * axis, _cross_matrix(axis)]), r)   # k k^T r and k x r
    along = parts[:3]
    ortho = r - along
    along += centre[:, None]
    return _combine(along, ortho, parts[3:], sin, cos)


def _turn_about_x(columns: np.ndarray, centre: np.ndarray, sin: np.ndarray, cos: np.ndarray) -> np.ndarray:
    """``_turn_about`` the x axis, the products with the axis's zeros and ones left out (the
    same operations on what remains, so the same numbers)."""
    out = np.empty_like(columns)
    np.subtract(columns[0], centre[0], out=out[0])
    out[0] += centre[0]
    ry, rz = columns[1] - centre[1], columns[2] - centre[2]
    y, z = out[1], out[2]
    np.multiply(ry, cos, out=y)
    y += centre[1]
    y -= rz * sin
    np.multiply(rz, cos, out=z)
    z += centre[2]
    z += ry * sin
    return out


class FramePlan:
    """The compiled rig ``rig`` (``procedures.CompiledRig``) laid out for one frame's evaluation
    (module docstring); ``apply`` gives the frame's points."""

    def __init__(self, rig):
        self.rig, self.n = rig, rig.n
        self.rest = np.asarray(rig.rest, dtype=np.float64)
        local = self._order(rig)
        self.rest_block = np.ascontiguousarray(self.rest[self.support].T)   # (3, S)
        self.flat_support = _flat_by_coordinate(self.support).ravel()
        self.early = _Sum(rig.early_fields, local)
        self.late = _Sum(rig.late_fields, local)
        column = {**{k: (self.early, j) for k, j in self.early.column.items()},
                  **{k: (self.late, j) for k, j in self.late.column.items()}}
        # field name -> (sum, column, basic parameter)
        self.fields = {name: (*column[name], basic) for name, (_, _, basic) in rig.fields.items()}
        # CLOSE_*_LIP -> its three columns in the early sum (None: the rig has no such lip)
        self.closing = [(name, [self.early.column[name, j] for j in range(3)] if region in rig.closing else None)
                        for name, region in _CLOSING]
        # per-row angles: one buffer of the frame's angles, a slice of it per turn
        angles = 0

        def span(k):
            nonlocal angles
            angles += k
            return slice(angles - k, angles)

        self.jaw = None
        if rig.jaw is not None:
            g = _Group(local, rig.regions["jaw"].indices)
            _, along, ortho, cross, weights = rig.jaw
            self.jaw = (g.at, g.rows(along), g.rows(ortho), g.rows(cross), g.rows(weights), span(len(weights)))
        if rig.closing:
            self.lip_marks = (local[rig.marks["upper_lip"]], local[rig.marks["lower_lip"]])
        self.lids = {}
        for tag, _ in SIDES:
            lids = rig.lids[tag]
            self.lids[tag] = None
            if lids is None:
                continue
            entry = {"centre": lids["centre"], "lift": None, "parts": []}
            for part in ("upper", "lower"):
                idx, closing, weights, _ = lids[part]
                g = _Group(local, idx)
                entry["parts"].append((g.at, g.rows(closing), g.rows(weights), span(len(idx)),
                                       1.0 if part == "upper" else -1.0, 1.0 if part == "upper" else 0.4))
            if lids["lift"] is not None:
                rows, stretch, _ = lids["lift"]
                g = _Group(local, rows)
                entry["lift"] = (g.at, g.rows(stretch))
            self.lids[tag] = entry
        # the lids' turns in as few products as the block allows: (tags, columns, centres, angles)
        self.lid_turns = {}
        for tags in [(tag,) for tag, _ in SIDES] + [tuple(tag for tag, _ in SIDES)]:
            parts = [(self.lids[tag], part) for tag in tags if self.lids[tag] for part in self.lids[tag]["parts"]]
            if len(parts) < 2 * len(tags):
                continue
            joined = _joined([part[0] for _, part in parts]), _joined([part[3] for _, part in parts])
            if joined[0] is None or joined[1] is None:
                self.lid_turns[tags] = [(part[0], lids["centre"], part[3]) for lids, part in parts]
                continue
            joined = (_Columns(np.arange(joined[0].start, joined[0].stop), len(self.support)), joined[1])
            centres = np.concatenate([np.repeat(lids["centre"][:, None], part[3].stop - part[3].start, axis=1)
                                      for lids, part in parts], axis=1)
            self.lid_turns[tags] = [(joined[0], centres if len(tags) > 1 else parts[0][0]["centre"], joined[1])]
        self.balls = {}
        for tag, _ in SIDES:
            ball = rig.regions.get(f"{tag}_eyeball")
            if ball is not None and tag in rig.eye_centre:
                self.balls[tag] = (_Group(local, ball.indices).at, rig.eye_centre[tag])
        self.targets = {}
        for name, (rows, delta) in rig.targets.items():
            g = _Group(local, rows)
            self.targets[name] = (g.at, g.rows(np.asarray(delta, dtype=np.float64).T))
        self._head(rig, local, span)
        self.n_angles = angles

    def _order(self, rig) -> np.ndarray:
        """Set ``support`` (S,), the rows any procedure before the head's turn moves, in the
        block's order; returns (V,) each row's column in the block (-1: not in it).

        The order: the early translations' rows outside the jaw, those in it, the jaw's other
        rows, then each further group's rows not in one before (a group disjoint from those
        before is a slice). The head's fading rows go where the early translations meet the
        jaw (last of the one, first of the other), where a soft jaw runs down the neck."""
        n = rig.n
        early_idx = [idx for _, idx, _ in rig.early_fields]
        jaw_idx = [rig.regions["jaw"].indices] if rig.jaw is not None else []
        # both eyes' lids side by side (one turn for a blink of both), then the brows (which
        # may share rows with the lids: turned twice a frame, the lids gain more from a slice),
        # the eyeballs
        others = [rig.lids[tag][part][0] for tag, _ in SIDES if rig.lids[tag] is not None
                  for part in ("upper", "lower")]
        others += [idx for _, idx, _ in rig.late_fields]
        others += [rig.lids[tag]["lift"][0] for tag, _ in SIDES if rig.lids[tag] and rig.lids[tag]["lift"]]
        for tag, _ in SIDES:
            ball = rig.regions.get(f"{tag}_eyeball")
            if ball is not None and tag in rig.eye_centre:
                others.append(ball.indices)
        others += [rows for rows, _ in rig.targets.values()]
        if rig.closing:
            others.append(np.array([rig.marks["upper_lip"], rig.marks["lower_lip"]]))
        support = np.unique(np.concatenate(early_idx + jaw_idx + others + [_NOTHING]))
        rank = np.zeros(n, dtype=np.int64)
        for k in range(len(others) - 1, -1, -1):   # the first group a row is in wins
            rank[others[k]] = 3 + k
        in_early, in_jaw = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        for idx in early_idx:
            in_early[idx] = True
        for idx in jaw_idx:
            in_jaw[idx] = True
        rank[in_jaw & ~in_early] = 2
        rank[in_early & in_jaw] = 1
        rank[in_early & ~in_jaw] = 0
        head = rig.regions.get("head")
        fading = np.zeros(n, dtype=bool)
        if head is not None:
            fading[head.part] = True
        place = np.where(rank == 1, fading.astype(np.int64), np.where(rank == 2, 1 - fading, 0))
        support = support[np.lexsort((support, place[support], rank[support]))]
        local = np.full(n, -1, dtype=np.int64)
        local[support] = np.arange(len(support))
        self.support = support
        return local

    def _head(self, rig, local: np.ndarray, span) -> None:
        """The head's turn laid out: the support's rows fading and outside the head, and the
        other rows by kind (turned from the rest points in the output pass)."""
        head = self.head = rig.regions.get("head")
        if head is None:
            return
        n = self.n
        weight = np.zeros(n)
        weight[head.part] = head.part_w
        fading, inside = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        fading[head.part] = inside[head.indices] = True
        in_support = local >= 0
        s_part = np.flatnonzero(fading[self.support])
        self.head_support_outside = _Columns(np.flatnonzero(~inside[self.support]), len(self.support))
        self.head_mostly = head.mostly
        # the fading rows, the support's (from the block) and the others (from the rest points)
        # turned together: (3, K) with the others' rest coordinates in place, the support's
        # columns in the block, the others' coordinates in the output, the weights, the angles
        part = head.part[~in_support[head.part]]
        fading_rows = np.zeros((3, len(s_part) + len(part)))
        fading_rows[:, len(s_part):] = self.rest[part].T
        self.head_fading = (fading_rows, _Columns(s_part, len(self.support)), _flat_by_coordinate(part).ravel(),
                            np.concatenate([weight[self.support[s_part]], weight[part]]),
                            span(len(s_part) + len(part)))
        # the other rows outside the head put back (after a turn of the whole mesh), or the
        # ones at weight 1 turned
        if self.head_mostly:
            rows = head.outside[~in_support[head.outside]]
            self.head_outside = (_flat_by_coordinate(rows).ravel(), np.ascontiguousarray(self.rest[rows].T).ravel())
        else:
            rows = head.full[~in_support[head.full]]
            self.head_full = (_flat_by_coordinate(rows).ravel(), np.ascontiguousarray(self.rest[rows].T))

    # a frame -----------------------------------------------------------------------------
    def apply(self, values: dict, basics: dict) -> np.ndarray:
        """(V, 3) float64 points at ``values`` {parameter: value} with ``basics`` {name: mm or
        degrees} (``procedures.CompiledRig.apply``)."""
        rig = self.rig
        value = values.get
        targets = self.targets
        block = self.rest_block.copy()
        early, late = np.zeros(len(self.early.column)), np.zeros(len(self.late.column))
        sums = {self.early: early, self.late: late}

        def field(name, amount):  # sets the field's coefficient in its sum
            entry = self.fields.get(name)
            if entry is not None and amount:
                group, j, basic = entry
                sums[group][j] = amount * basics[basic]

        def add_target(name, amount):
            if amount:
                at, delta = targets[name]
                at.add(block, amount * delta)

        def target(name, amount) -> bool:
            """Apply the procedure as its target(s); False when it keeps (also) its geometric form."""
            if not targets:
                return False
            if name in targets:
                add_target(name, amount)
                return True
            weights = target_weights(name, amount, targets, basics, values)
            if weights is None:
                return False
            for shape, weight in weights:
                add_target(shape, weight)
            return name not in ALSO_GEOMETRIC

        # the frame's angles first (the targets of the procedures that have them are applied
        # later, in their place in the order)
        angles = np.zeros(self.n_angles)
        jaw = value("VERTICAL_JAW", 0.0)
        jaw_turns = jaw and self.jaw is not None and not self._as_target("VERTICAL_JAW")
        if jaw_turns:
            np.multiply(self.jaw[4], jaw * math.radians(basics["JAW_MAX"]), out=angles[self.jaw[5]])
        blinks = {}
        for tag, name in _EYELIDS:
            amount = value(name, 0.0)
            lids = self.lids[tag]
            if not amount or lids is None or self._as_target(name):
                continue
            blinks[tag] = amount
            open_wide = math.radians(basics["EYELID_OPEN_MAX"])
            for _, closing, weights, where, sign, share in lids["parts"]:
                # sign * (amount * closing), as the rows' turn took it (negation is exact)
                a = angles[where]
                if amount > 0:
                    np.multiply(closing, sign * amount, out=a)
                else:
                    np.multiply(weights, sign * amount, out=a)
                    a *= open_wide
                    if share != 1.0:
                        a *= share
        head_turn = None
        if self.head is not None:
            nod, turn_, roll = (0.0 if self._as_target(name) else value(name, 0.0)
                                for name in _HEAD)
            if nod or turn_ or roll:
                head_turn = (rotation_matrix([0, 0, 1], -math.radians(roll * basics["ROLL_MAX"]))
                             @ rotation_matrix([0, 1, 0], math.radians(turn_ * basics["TURN_MAX"]))
                             @ rotation_matrix([1, 0, 0], math.radians(nod * basics["NOD_MAX"])))
                axis, angle = _axis_angle(head_turn)
                np.multiply(self.head_fading[3], angle, out=angles[self.head_fading[4]])
        sin, cos = _sin_cos(angles)

        if not target("VERTICAL_JAW", jaw) and jaw_turns:
            at, along, ortho, cross, _, where = self.jaw
            at.set(block, _combine(along, ortho, cross, sin[where], cos[where]))
        if rig.closing:   # the gap the jaw left, measured before either lip moves
            upper, lower = self.lip_marks
            opened = block[:, lower] - block[:, upper]
        for name, columns in self.closing:
            amount = value(name, 0.0)
            if target(name, amount) or not amount or columns is None:
                continue
            for j in range(3):
                early[columns[j]] = amount * opened[j]
        for name, names in _TRANSLATIONS:
            amount = value(name, 0.0)
            if not target(name, amount):
                for f in names:
                    field(f, amount)
        self.early.add_to(block, early)
        both = self.lid_turns.get(tuple(blinks))
        if len(blinks) == len(_EYELIDS) and both is not None and len(both) == 1:
            # a blink of both eyes (no lid is a target then) in one turn: their rows are apart
            at, centre, where = both[0]
            at.set(block, _turn_about_x(at.get(block), centre, sin[where], cos[where]))
            for tag, amount in blinks.items():
                self._lift(block, tag, amount)
        else:
            for tag, name in _EYELIDS:
                if tag not in blinks:
                    target(name, value(name, 0.0))
                    continue
                for at, centre, where in self.lid_turns[tag,]:
                    at.set(block, _turn_about_x(at.get(block), centre, sin[where], cos[where]))
                self._lift(block, tag, blinks[tag])
        for tag, h_name, v_name in _EYES:
            h, vv = value(h_name, 0.0), value(v_name, 0.0)
            h = 0.0 if target(h_name, h) else h
            vv = 0.0 if target(v_name, vv) else vv
            ball = self.balls.get(tag)
            if (h or vv) and ball is not None:
                at, centre = ball
                turn = (rotation_matrix([0, 1, 0], math.radians(h * basics["H_MAX"]))
                        @ rotation_matrix([1, 0, 0], -math.radians(vv * basics["V_MAX"])))
                turned = matrix_times(turn, at.get(block))
                turned += (centre - turn @ centre)[:, None]
                at.set(block, turned)
        for name in _BROWS:
            amount = value(name, 0.0)
            if not target(name, amount):
                field(name, amount)
        self.late.add_to(block, late)
        for name in rig.free_targets:
            target(name, value(name, 0.0))
        # the head turns last; a head parameter given as a target is that target instead
        for name in _HEAD:
            target(name, value(name, 0.0))
        if head_turn is None:
            out = self.rest.copy()
            out.reshape(-1)[self.flat_support] = block.ravel()
            return out
        return self._turn_head(block, head_turn, axis, sin, cos)

    def _lift(self, block: np.ndarray, tag: str, amount: float) -> None:
        """The lids of a closing eye ``tag`` meet over the eyeball (``CompiledRig._lid_lift``)."""
        lids = self.lids[tag]
        if amount > 0 and lids["lift"] is not None:
            at, stretch = lids["lift"]
            moved = at.get(block)
            rows = moved[1:]
            rows += (rows - lids["centre"][1:, None]) * (amount * stretch)
            if at.flat is not None:   # (a slice's are the block's own)
                at.set(block, moved)

    def _as_target(self, name: str) -> bool:
        """Whether the procedure ``name`` is its shape target(s) alone, with no geometric form
        (what ``target`` in ``apply`` returns), without applying them."""
        targets = self.targets
        if not targets:
            return False
        # a procedure's targets are used when the actor has all of them, whatever its value
        return name in targets or (target_weights(name, 0.0, targets, {}, {}) is not None
                                   and name not in ALSO_GEOMETRIC)

    def _turn_head(self, block: np.ndarray, turn: np.ndarray, axis: np.ndarray, sin: np.ndarray,
                   cos: np.ndarray) -> np.ndarray:
        """(V, 3): the rest points with ``block`` (3, S) over the support, turned by the head's
        ``turn`` (3, 3) (about ``axis`` (3,)) about the pivot, its fading rows by their weight's
        share of the angle (sines and cosines in ``sin``, ``cos``)."""
        c = self.rig.pivot
        shift = c - turn @ c
        if self.head_mostly:
            # the whole mesh turned from the rest points, block by block; the rows outside the
            # head put back
            out = np.empty_like(self.rest)
            transposed = np.ascontiguousarray(turn.T)   # numpy multiplies by a transposed view 3x slower
            tiled = np.tile(shift, min(HEAD_ROWS, len(out)))
            for a in range(0, len(out), HEAD_ROWS):
                turned = out[a:a + HEAD_ROWS]
                np.matmul(self.rest[a:a + HEAD_ROWS], transposed, out=turned)
                turned = turned.reshape(-1)
                np.add(turned, tiled[:len(turned)], out=turned)
            flat, rows = self.head_outside
            out.reshape(-1)[flat] = rows
        else:
            out = self.rest.copy()
            flat, rows = self.head_full
            turned = matrix_times(turn, rows)
            turned += shift[:, None]
            out.reshape(-1)[flat] = turned.ravel()
        # the support turned whole, then its fading rows (with the others) by their own angles
        # and its rows outside the head as they were
        turned = matrix_times(turn, block)
        turned += shift[:, None]
        rows, at, flat, _, where = self.head_fading
        if where.stop > where.start:
            rows = rows.copy()
            n = rows.shape[1] - len(flat) // 3
            rows[:, :n] = at.get(block)
            rows = _turn_about(rows, c, axis, sin[where], cos[where])
            at.set(turned, rows[:, :n])
            out.reshape(-1)[flat] = rows[:, n:].ravel()
        at = self.head_support_outside
        if at.n:
            at.set(turned, at.get(block))
        out.reshape(-1)[self.flat_support] = turned.ravel()
        return out
