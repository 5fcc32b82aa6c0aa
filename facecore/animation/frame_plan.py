"""One frame of the compiled rig, evaluated on the vertices that move (``CompiledRig.apply``).

``FramePlan(rig)`` lays out, once per rig, the rows that any procedure before the head's turn
moves (the support S: jaw, lips, mouth corners, cheeks, lids, eyeballs, brows, the shape
targets) as one block (S, 3), every procedure's rows as positions in it with their per-row
data, the sums of translation fields by classes of rows (the rows a class holds moved by the
same fields), and the head's turn as the runs of rows it turns wholly or leaves, its fading
rows, and each block row's kind. A frame then

1. decides, in Python, what the procedures do at these values, in their fixed order
   (``procedures`` module docstring): the per-row angles' factors, the coefficients of the
   translations summed before the lids and of the brows', the eyes' and the head's turns, and
   which shape targets are added where; this is the frame's program;
2. runs it in one compiled call (``frame_kernel.frame``): the sines of every per-row angle in
   one vectorised series evaluation, the procedures on the block, then the output: the rest
   points run by run as the head moves them, its fading rows, the block's rows.

The arithmetic is the numpy frame plan's before it (``tests/core/reference/frame_plan_v2.py``),
step for step and bit for bit where BLAS sums a 3x3 product as an FMA chain (``frame_kernel``).
Against the first evaluation over the whole mesh (``reference/procedures_v1.py``) two steps round
differently in the last bits, as that plan's did: the eyes' and the head's 3x3 products (of
each row's coordinates by the matrix's rows; the first multiplied rows by the transposed matrix
and added the shift blocked), and a frame with a per-row angle beyond the series' 1.5 rad, which
takes numpy's sine and cosine for all of them.
"""
from __future__ import annotations

import bisect
import math
import threading
from types import SimpleNamespace

import numpy as np

from .._lazy import lazy_module
from .arkit import ALSO_GEOMETRIC, target_weights
from .rig import SIDES
from .turns import (
    _SERIES_LIMIT,
    _SIN_SERIES,
    _TERMS_UP_TO,
    _axis_angle,
    rotation_entries,
)

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs;
# numba (the frame's kernel) on the first frame
sparse = lazy_module("scipy.sparse")
kernel = lazy_module("facecore.animation.frame_kernel")
_NOTHING = np.zeros(0, dtype=np.int64)
# the kernel's steps (``frame_kernel``: the same numbers)
JAW, TARGET, GAP, CLOSE, EARLY, LID, LIFT, EYE, LATE = range(9)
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
# the spans of the frame's angles: the jaw's rows, each side's upper and lower lid (SIDES'
# order), the head's fading rows
_JAW_SPAN, _HEAD_SPAN, _N_SPANS = 0, 5, 6
# the series to n terms for the kernel: its coefficients padded with zeros to eleven
# (``frame_kernel._sines``); numpy's sines given, none
_COEFFICIENTS = {n: np.array(_SIN_SERIES[:n] + (0.0,) * (len(_SIN_SERIES) - n)) for n in _TERMS_UP_TO}
_COEFFICIENTS[0] = np.zeros(len(_SIN_SERIES))
# the largest x^2 each number of terms takes, from the fewest (increasing)
_FEWEST_TERMS, _TERM_LIMITS = min(_TERMS_UP_TO), [_TERMS_UP_TO[n] for n in sorted(_TERMS_UP_TO)]
_EMPTY = np.zeros(0)
_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)


def _ints(a) -> np.ndarray:
    """int64, C-contiguous, writable: the kernel is compiled for one type of each argument."""
    return np.array(a, dtype=np.int64, order="C")


def _floats(a) -> np.ndarray:
    return np.array(a, dtype=np.float64, order="C")


def _ragged(parts: list, width: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """((len(parts) + 1,) starts, the parts concatenated): part k is [starts[k], starts[k + 1])."""
    ptr = _ints(np.concatenate([[0], np.cumsum([len(p) for p in parts])]))
    empty = np.zeros(0) if width is None else np.zeros((0, width))
    return ptr, np.concatenate([np.asarray(p) for p in parts] + [empty])


class _Sum:
    """Displacement fields added in one sparse product: delta = M c on the rows that any field
    moves, c (C,) the frame's coefficients, the rows in classes (``frame_kernel._sum_into``):
    the rows a class holds are moved by the same fields, and its (3,) unit displacements are
    stored field after field, each field's over the class's rows in a row (one contiguous loop
    a field in the kernel). Each row's fields stay in field order, the order the rig summed
    them in before. ``local`` (V,): each row's position in the block. ``column``: field key ->
    column; ``arrays``: the kernel's (classes' starts (G + 1,), their rows' positions (R,),
    classes' field starts (G + 1,), fields (M,), units (3N,) flat); ``widest``: the most rows
    in a class."""

    def __init__(self, fields: list, local: np.ndarray):
        self.column = {key: j for j, (key, _, _) in enumerate(fields)}
        if not fields:
            self.widest, self.arrays = 0, (_ints([0]), _NOTHING, _ints([0]), _NOTHING, np.zeros(0))
            return
        rows = np.unique(np.concatenate([np.asarray(idx, dtype=np.int64) for _, idx, _ in fields] + [_NOTHING]))
        at = [np.searchsorted(rows, idx) for _, idx, _ in fields]
        # each row's fields (a field's rows are its region's, each once), and the classes of
        # rows with the same fields, in field order within each
        moved = np.zeros((len(rows), len(fields)), dtype=bool)
        for j, a in enumerate(at):
            moved[a, j] = True
        kinds, of_row = np.unique(moved, axis=0, return_inverse=True)
        of_row = of_row.reshape(-1)
        order = np.argsort(of_row, kind="stable")
        classes = np.searchsorted(of_row[order], np.arange(len(kinds) + 1))
        place = np.empty(len(rows), dtype=np.int64)
        place[order] = np.arange(len(rows))   # each row's place among the classes' rows
        class_fields = [np.flatnonzero(k) for k in kinds]
        offsets = np.cumsum([0] + [3 * len(f) * (b - a) for f, a, b in zip(class_fields, classes, classes[1:])])
        units = np.zeros(offsets[-1])
        for j, ((_, _, unit), a) in enumerate(zip(fields, at)):
            unit = np.asarray(unit, dtype=np.float64).reshape(-1, 3)
            g = of_row[a]   # field j's rows' classes, and each row's place within its class
            q = np.array([np.searchsorted(f, j) for f in class_fields], dtype=np.int64)[g]
            within = place[a] - classes[g]
            start = offsets[g] + 3 * q * (classes[g + 1] - classes[g]) + 3 * within
            units[(start[:, None] + np.arange(3)).reshape(-1)] = unit.reshape(-1)
        self.widest = int(np.diff(classes).max(initial=0))
        self.arrays = (_ints(classes), _ints(local[rows[order]]),
                       _ints(np.cumsum([0] + [len(f) for f in class_fields])),
                       _ints(np.concatenate(class_fields + [_NOTHING])), _floats(units))

    def with_coefficients(self, coefficients: np.ndarray) -> tuple:
        return (*self.arrays, coefficients)


def _once(rows: np.ndarray, data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``rows`` (K,) and their ``data`` (K,) with each row once, its last entry kept (what a
    numpy fancy assignment of them kept)."""
    _, last = np.unique(rows[::-1], return_index=True)
    keep = np.sort(len(rows) - 1 - last)
    return rows[keep], data[keep]


class FramePlan:
    """The compiled rig ``rig`` (``procedures.CompiledRig``) laid out for one frame's evaluation
    (module docstring); ``apply`` gives the frame's points."""

    def __init__(self, rig):
        self.rig, self.n = rig, rig.n
        self._local = threading.local()
        rest = _floats(rig.rest)
        local = self._support(rig)
        self.early = _Sum(rig.early_fields, local)
        self.late = _Sum(rig.late_fields, local)
        column = {**{k: (0, j) for k, j in self.early.column.items()},
                  **{k: (1, j) for k, j in self.late.column.items()}}
        self.n_fields = (len(self.early.column), len(self.late.column))
        # field name -> (sum, column, basic parameter); a procedure's: [(sum, column, basic)]
        self.fields = {name: (*column[name], basic) for name, (_, _, basic) in rig.fields.items()}
        self.procedure_fields = {name: [self.fields[f] for f in names if f in self.fields]
                                 for name, names in _TRANSLATIONS + tuple((b, (b,)) for b in _BROWS)}
        # CLOSE_*_LIP -> True when the rig has the lip (its columns in the early sum: below)
        self.closing = [(name, region in rig.closing) for name, region in _CLOSING]
        closing_cols = np.full((2, 3), -1, dtype=np.int64)
        for k, (name, region) in enumerate(_CLOSING):
            if region in rig.closing:
                closing_cols[k] = [self.early.column[name, j] for j in range(3)]
        lips = [local[rig.marks["upper_lip"]], local[rig.marks["lower_lip"]]] if rig.closing else [0, 0]
        # the frame's angles, span by span (``_Spans``)
        spans = _Spans()
        span = spans.add

        # the jaw's and the head's fading rows' angles are their weights' (times the frame's
        # factors): each weight once, each row its weight's index (half the sines to take)
        jaw_pos, jaw_angle, jaw_terms = _NOTHING, _NOTHING, [np.zeros((0, 3))] * 3
        self.has_jaw = rig.jaw is not None
        if self.has_jaw:
            _, along, ortho, cross, weights = rig.jaw
            jaw_pos = local[rig.regions["jaw"].indices]
            jaw_terms = [np.asarray(t).T for t in (along, ortho, cross)]
            weights, jaw_angle = np.unique(np.asarray(weights, dtype=np.float64), return_inverse=True)
            span(weights)
        else:
            span(np.zeros(0))
        # the lids: per side (SIDES) upper and lower, each a span of angles; None: no lids
        self.lids, lid_pos, lid_centre, lift_pos, lift_stretch, lift_centre = {}, [], [], [], [], []
        for t, (tag, _) in enumerate(SIDES):
            lids = rig.lids[tag]
            self.lids[tag] = None if lids is None else {"lift": lids["lift"] is not None, "parts": []}
            for part in ("upper", "lower"):
                if lids is None:
                    lid_pos.append(_NOTHING)
                    lid_centre.append(np.zeros(3))
                    span(np.zeros(0))
                    continue
                idx, closing, weights, _ = lids[part]
                lid_pos.append(local[idx])
                lid_centre.append(lids["centre"])
                span(closing, weights)
                self.lids[tag]["parts"].append((2 * t + (part == "lower"), 1.0 if part == "upper" else -1.0,
                                                1.0 if part == "upper" else 0.4))
            if lids is not None and lids["lift"] is not None:
                rows, stretch, _ = lids["lift"]
                rows, stretch = _once(np.asarray(rows), np.asarray(stretch, dtype=np.float64))
                lift_pos.append(local[rows])
                lift_stretch.append(stretch)
                lift_centre.append(lids["centre"])
            else:
                lift_pos.append(_NOTHING)
                lift_stretch.append(np.zeros(0))
                lift_centre.append(np.zeros(3))
        # the eyeballs
        self.balls, ball_pos = set(), []
        for tag, _ in SIDES:
            ball = rig.regions.get(f"{tag}_eyeball")
            if ball is not None and tag in rig.eye_centre:
                self.balls.add(tag)
                ball_pos.append(local[ball.indices])
            else:
                ball_pos.append(_NOTHING)
        self.eye_centre = rig.eye_centre
        self.pivot = _floats(rig.pivot)
        # a frame's eyes and head that do not turn (the kernel only reads them)
        self._still_eyes = (np.zeros((2, 3, 3)), np.zeros((2, 3)))
        self._still_head = (0, np.eye(3), np.zeros(3), self.pivot, np.zeros(3))
        # the shape targets: name -> its index
        self.targets = {}
        target_pos, target_delta = [], []
        for name, (rows, delta) in rig.targets.items():
            self.targets[name] = len(target_pos)
            target_pos.append(local[rows])
            target_delta.append(np.asarray(delta, dtype=np.float64))
        head_rows = self._head(rig, spans, local)
        self.n_angles = spans.total
        self.span_ptr = _ints(np.concatenate([[0], np.cumsum(spans.sizes)]))
        # the largest |source| of each span, (2, 6): a frame's largest angle without computing
        # them (rounding is monotone: the largest product is the largest source's)
        self.largest = [[float(np.abs(s).max()) if len(s) else 0.0 for s in rows] for rows in spans.rows]
        self.angle_sources = _floats([np.concatenate(rows + [np.zeros(0)]) for rows in spans.rows])
        lid_ptr, lid_pos = _ragged(lid_pos)
        lift_ptr, lift_pos = _ragged(lift_pos)
        ball_ptr, ball_pos = _ragged(ball_pos)
        target_ptr, target_pos = _ragged(target_pos)
        self.layout = (rest, _floats(rest[self.support]), self.support, *head_rows,
                       _ints(jaw_pos), _ints(jaw_angle.reshape(-1)), *(_floats(t) for t in jaw_terms),
                       lid_ptr, _ints(lid_pos), _floats(lid_centre),
                       lift_ptr, _ints(lift_pos), _floats(np.concatenate(lift_stretch)), _floats(lift_centre),
                       ball_ptr, _ints(ball_pos), _ints(lips), closing_cols,
                       target_ptr, _ints(target_pos), _floats(np.concatenate(target_delta + [np.zeros((0, 3))])))

    # a frame -----------------------------------------------------------------------------
    def apply(self, values: dict, basics: dict) -> np.ndarray:
        """(V, 3) float64 points at ``values`` {parameter: value} with ``basics`` {name: mm or
        degrees} (``procedures.CompiledRig.apply``)."""
        rig = self.rig
        value = values.get
        targets = self.targets
        steps, amounts = [], []   # the frame's program: steps flat (step, argument), their values
        sums = ([0.0] * self.n_fields[0], [0.0] * self.n_fields[1])

        def fields(name, amount):  # sets the coefficients of the procedure's fields in their sums
            if amount:
                for which, j, basic in self.procedure_fields[name]:
                    sums[which][j] = amount * basics[basic]

        def target(name, amount) -> bool:
            """Apply the procedure as its target(s); False when it keeps (also) its geometric form."""
            if not targets:
                return False
            if name in targets:
                weights = [(name, amount)]
            else:
                weights = target_weights(name, amount, targets, basics, values)
                if weights is None:
                    return False
            for shape, weight in weights:
                if weight:
                    steps.extend((TARGET, targets[shape]))
                    amounts.append(weight)
            return name in targets or name not in ALSO_GEOMETRIC

        # the frame's angles: each span's source and factors (the targets of the procedures
        # that have them are applied later, in their place in the order)
        on, source, factors = [0] * _N_SPANS, [0] * _N_SPANS, [1.0] * (3 * _N_SPANS)
        jaw = value("VERTICAL_JAW", 0.0)
        jaw_turns = jaw and self.has_jaw and not self._as_target("VERTICAL_JAW")
        if jaw_turns:
            on[_JAW_SPAN], factors[3 * _JAW_SPAN] = 1, jaw * math.radians(basics["JAW_MAX"])
        blinks = {}
        for tag, name in _EYELIDS:
            amount = value(name, 0.0)
            lids = self.lids[tag]
            if not amount or lids is None or self._as_target(name):
                continue
            blinks[tag] = amount
            open_wide = math.radians(basics["EYELID_OPEN_MAX"])
            for part, sign, share in lids["parts"]:
                # sign * (amount * closing), as the rows' turn took it (negation is exact); an
                # opening lid by its weights, the widest opening and its share of it
                s = 1 + part
                on[s], factors[3 * s] = 1, sign * amount
                if not amount > 0:
                    source[s], factors[3 * s + 1], factors[3 * s + 2] = 1, open_wide, share
        head_turns = False
        if self.head is not None:
            nod, turn_, roll = (0.0 if self._as_target(name) else value(name, 0.0) for name in _HEAD)
            head_turns = bool(nod or turn_ or roll)
        matrices = []   # the frame's turns' entries (``turns.rotation_entries``), one array
        if head_turns:
            matrices += [rotation_entries(_Z, -math.radians(roll * basics["ROLL_MAX"])),
                         rotation_entries(_Y, math.radians(turn_ * basics["TURN_MAX"])),
                         rotation_entries(_X, math.radians(nod * basics["NOD_MAX"]))]
        # the eyes' turns (horizontal, then vertical); a look given as a target turns by 0
        looks = {}
        for t, (tag, h_name, v_name) in enumerate(_EYES):
            h, vv = value(h_name, 0.0), value(v_name, 0.0)
            if targets:
                h = 0.0 if self._as_target(h_name) else h
                vv = 0.0 if self._as_target(v_name) else vv
            if (h or vv) and tag in self.balls:
                looks[t] = len(matrices)
                matrices += [rotation_entries(_Y, math.radians(h * basics["H_MAX"])),
                             rotation_entries(_X, -math.radians(vv * basics["V_MAX"]))]
        matrices = np.array(matrices) if matrices else None
        if head_turns:
            head_turn = (matrices[0] @ matrices[1]) @ matrices[2]
            axis, angle = _axis_angle(head_turn)
            on[_HEAD_SPAN], factors[3 * _HEAD_SPAN] = 1, angle
        angles = (self.angle_sources, self.span_ptr, _ints(source + on), _floats(factors),
                  *self._sines(on, source, factors))

        if not target("VERTICAL_JAW", jaw) and jaw_turns:
            steps.extend((JAW, 0)); amounts.append(0.0)
        if rig.closing:   # the gap the jaw left, measured before either lip moves
            steps.extend((GAP, 0)); amounts.append(0.0)
        for k, (name, has) in enumerate(self.closing):
            amount = value(name, 0.0)
            if target(name, amount) or not amount or not has:
                continue
            steps.extend((CLOSE, k)); amounts.append(amount)
        for name, _ in _TRANSLATIONS:
            amount = value(name, 0.0)
            if not target(name, amount):
                fields(name, amount)
        steps.extend((EARLY, 0)); amounts.append(0.0)
        for t, (tag, name) in enumerate(_EYELIDS):
            if tag not in blinks:
                target(name, value(name, 0.0))
                continue
            for part, _, _ in self.lids[tag]["parts"]:
                steps.extend((LID, part)); amounts.append(0.0)
            if blinks[tag] > 0 and self.lids[tag]["lift"]:   # the lids meet over the eyeball
                steps.extend((LIFT, t)); amounts.append(blinks[tag])
        eye_turn, eye_shift = self._still_eyes
        if looks:
            eye_turn, eye_shift = np.zeros((2, 3, 3)), np.zeros((2, 3))
        for t, (tag, h_name, v_name) in enumerate(_EYES):
            target(h_name, value(h_name, 0.0))
            target(v_name, value(v_name, 0.0))
            if t in looks:
                k = looks[t]
                turn = matrices[k] @ matrices[k + 1]
                centre = self.eye_centre[tag]
                eye_turn[t], eye_shift[t] = turn, centre - turn @ centre
                steps.extend((EYE, t)); amounts.append(0.0)
        for name in _BROWS:
            amount = value(name, 0.0)
            if not target(name, amount):
                fields(name, amount)
        steps.extend((LATE, 0)); amounts.append(0.0)
        for name in rig.free_targets:
            target(name, value(name, 0.0))
        # the head turns last; a head parameter given as a target is that target instead
        for name in _HEAD:
            target(name, value(name, 0.0))
        program = (_ints(steps), _floats(amounts), eye_turn, eye_shift)
        if head_turns:
            head = (1, head_turn, self.pivot - head_turn @ self.pivot, self.pivot, axis)
        else:
            head = self._still_head
        return kernel.frame(self.layout, angles, (self.early.with_coefficients(_floats(sums[0])),
                                                  self.late.with_coefficients(_floats(sums[1]))), program, head,
                            self._scratch())

    def _scratch(self) -> tuple:
        """The calling thread's scratch arrays for the kernel (``frame_kernel.frame``): a sum's
        class totals (3 x its widest class,), the angles' sines and cosines (A,) and the block
        (S, 3), made on the thread's first frame (a background job and the editor's thread may evaluate one rig at
        once)."""
        arrays = getattr(self._local, "arrays", None)
        if arrays is None:
            arrays = self._local.arrays = (np.empty(3 * max(self.early.widest, self.late.widest)),
                                           np.empty(self.n_angles), np.empty(self.n_angles),
                                           np.empty((len(self.support), 3)))
        return arrays

    def _sines(self, on: list, source: list, factors: list) -> tuple:
        """(terms, the series' coefficients, sin, cos): the series to ``terms`` terms for the
        frame's angles (``turns._sin_cos``: as many as the largest angle needs), or, with an
        angle beyond its 1.5 rad, terms 0 and numpy's sines and cosines of them all. ``factors``
        (18,): each span's three."""
        largest = 0.0
        for s in range(_N_SPANS):
            if on[s]:
                a = self.largest[source[s]][s] * abs(factors[3 * s])
                a = a * abs(factors[3 * s + 1])
                a = a * abs(factors[3 * s + 2])
                largest = max(largest, a * a)
        if largest <= _SERIES_LIMIT ** 2:
            terms = min(_FEWEST_TERMS + bisect.bisect_left(_TERM_LIMITS, largest), len(_SIN_SERIES))
            return terms, _COEFFICIENTS[terms], _EMPTY, _EMPTY
        angles = np.zeros(self.n_angles)
        for s in range(_N_SPANS):
            if on[s]:
                at = slice(self.span_ptr[s], self.span_ptr[s + 1])
                a = angles[at]
                np.multiply(self.angle_sources[source[s], at], factors[3 * s], out=a)
                a *= factors[3 * s + 1]
                a *= factors[3 * s + 2]
        return 0, _COEFFICIENTS[0], np.sin(angles), np.cos(angles)

    def _as_target(self, name: str) -> bool:
        """Whether the procedure ``name`` is its shape target(s) alone, with no geometric form
        (what ``target`` in ``apply`` returns), without applying them."""
        targets = self.targets
        if not targets:
            return False
        # a procedure's targets are used when the actor has all of them, whatever its value
        return name in targets or (target_weights(name, 0.0, targets, {}, {}) is not None
                                   and name not in ALSO_GEOMETRIC)

    def _support(self, rig) -> np.ndarray:
        """Set ``support`` (S,), the rows any procedure before the head's turn moves, in order;
        returns (V,) each row's position in the block (-1: not in it)."""
        groups = [idx for _, idx, _ in rig.early_fields + rig.late_fields]
        if rig.jaw is not None:
            groups.append(rig.regions["jaw"].indices)
        for tag, _ in SIDES:
            lids = rig.lids[tag]
            if lids is not None:
                groups += [lids["upper"][0], lids["lower"][0]]
                if lids["lift"] is not None:
                    groups.append(lids["lift"][0])
            ball = rig.regions.get(f"{tag}_eyeball")
            if ball is not None and tag in rig.eye_centre:
                groups.append(ball.indices)
        groups += [rows for rows, _ in rig.targets.values()]
        if rig.closing:
            groups.append(np.array([rig.marks["upper_lip"], rig.marks["lower_lip"]]))
        self.support = _ints(np.unique(np.concatenate([np.asarray(g, dtype=np.int64) for g in groups] + [_NOTHING])))
        local = np.full(rig.n, -1, dtype=np.int64)
        local[self.support] = np.arange(len(self.support))
        return local

    def _head(self, rig, spans, local: np.ndarray) -> tuple:
        """The head's turn laid out: how it turns each row of the block (S,) (-2 not, -1
        wholly, else the index of its own angle: the fading rows, whose weights are the last
        span of angles); the runs [start, stop) of the rows it turns wholly (H, 2) and of those
        it leaves (L, 2); its fading rows outside the block (F,) and their angles' indices (F,)."""
        head = self.head = rig.regions.get("head")
        kind = np.full(self.n, -2, dtype=np.int64)
        if head is None:
            spans.add(np.zeros(0))
        else:
            kind[head.full] = -1
            weights, angle = np.unique(np.asarray(head.part_w, dtype=np.float64), return_inverse=True)
            kind[head.part] = spans.total + angle.reshape(-1)
            spans.add(weights)

        def runs(rows: np.ndarray) -> np.ndarray:
            edges = np.diff(np.concatenate([[0], rows.astype(np.int8), [0]]))
            return _ints(np.stack([np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)], axis=1))

        fading = np.flatnonzero((kind >= 0) & (local < 0))
        return _ints(kind[self.support]), runs(kind == -1), runs(kind == -2), _ints(fading), _ints(kind[fading])


class _Spans:
    """The sources of a frame's angles, span by span: ``rows`` [primary, alternate] lists of
    (K,) float arrays (the alternate: what an opening lid turns by), ``sizes``."""

    def __init__(self):
        self.rows, self.sizes = ([], []), []

    def add(self, primary, alternate=None) -> None:
        primary = np.asarray(primary, dtype=np.float64)
        self.rows[0].append(primary)
        self.rows[1].append(primary if alternate is None else np.asarray(alternate, dtype=np.float64))
        self.sizes.append(len(primary))

    @property
    def total(self) -> int:
        return sum(self.sizes)


def warm_up() -> None:
    """Load the frame's kernel now (from numba's cache, or compiling it: several seconds the
    first time) by evaluating a frame of a four-row rig that has no procedures, so that the
    first slider move or played frame does not wait for it. Every argument of the kernel is
    built as for a real rig (the kernel has one compiled type for all of them); the editor
    calls this in a background job once its face is shown."""
    rig = SimpleNamespace(n=4, rest=np.eye(4, 3), early_fields=[], late_fields=[], fields={}, closing={},
                          marks={}, jaw=None, regions={}, lids={tag: None for tag, _ in SIDES}, eye_centre={},
                          targets={}, pivot=np.zeros(3), free_targets=[])
    FramePlan(rig).apply({}, {})
