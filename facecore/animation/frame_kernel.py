"""One frame of the rig as one compiled call (numba): ``frame_plan.FramePlan`` records the
frame's steps and ``frame`` runs them on the support's rows and writes the (V, 3) points.

``frame(layout, angles, sums, program, head, scratch)``:

1. the frame's per-row angles (the jaw's, the lids', the head's fading rows') and their sines
   and cosines, ``turns._sin_cos``'s series to the given number of terms, span by span, in one
   vectorised loop (or the sines numpy computed, ``terms`` 0);
2. the block (S, 3), the support's rest rows (the rows any procedure moves), changed by the
   program's steps in order: the jaw's turn, a shape target added, the lips' gap measured and
   their closing set, a sum of translation fields (a sparse product, each row's fields in
   order as scipy's ``csr_matvec`` added them), a lid's turn about the x axis, a lid's lift,
   an eye's turn;
3. the output, as the head moves each row: the rows it turns wholly and those it leaves, run
   by run from the rest points (one vectorised loop a run; the block's rows among them are
   written over after), its fading rows outside the block, each by its own angle, then the
   block's rows.

The arithmetic is the numpy evaluation's, operation by operation in the same order (no
fastmath: no reassociation, no fused multiply-add of the compiler's choosing). Where numpy
multiplied by a 3x3 (or 6x3) matrix, BLAS did it: OpenBLAS's kernels on this machine sum the
three products with fused multiply-adds, fma(a2, b2, fma(a1, b1, a0 b0)), which ``_dot3``
reproduces (``tests/core/test_frame_kernel.py`` checks it against numpy's matmul; on a
machine whose BLAS sums otherwise the two differ in the last bit).

This module imports numba: ``frame_plan`` loads it on the first frame.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from .._kernels import _compiled

# the steps of a frame's program: (step, argument) with a value
JAW, TARGET, GAP, CLOSE, EARLY, LID, LIFT, EYE, LATE = range(9)
# the spans of the angles: the jaw's rows, the four lids (SIDES' order: right upper, lower, left
# upper, lower), the head's fading rows
JAW_SPAN, N_SPANS = 0, 6


@intrinsic
def _fma(typingctx, a, b, c):
    """a b + c rounded once (LLVM's fma: the instruction where the machine has one)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        function = cgutils.get_or_insert_function(builder.module, ir.FunctionType(double, [double] * 3),
                                                  "llvm.fma.f64")
        return builder.call(function, args)

    return sig, codegen


@numba.njit(inline="always")
def _dot3(m, i, x, y, z):
    """Row i of the matrix m times (x, y, z), as OpenBLAS's dgemm sums it."""
    return _fma(m[i, 2], z, _fma(m[i, 1], y, m[i, 0] * x))


@numba.njit
def _sines(src, f0, f1, f2, sin, cos, start, stop, coefficients):
    """sin and cos of the angles src[k] f0 f1 f2, k in [start, stop), into ``sin`` and ``cos``:
    ``turns._sin_cos``'s series by Horner's rule, then cos = sqrt(1 - sin^2). ``coefficients``
    (11,) are the series' terms the frame takes and zeros after them: a zero term keeps the sum
    at +0 until the first term taken, and (0 + c) x^2 is c x^2 exactly, so eleven steps give the
    frame's sum bit for bit, and their fixed count keeps each angle's steps in registers, the
    angles side by side in vectors (on views from 0: indices that cannot be negative)."""
    c1, c2, c3, c4, c5 = coefficients[1], coefficients[2], coefficients[3], coefficients[4], coefficients[5]
    c6, c7, c8, c9, c10 = coefficients[6], coefficients[7], coefficients[8], coefficients[9], coefficients[10]
    src, sin, cos = src[start:stop], sin[start:stop], cos[start:stop]   # from 0: the loop vectorises
    for k in range(len(src)):
        x = src[k] * f0 * f1 * f2   # (a factor of 1 is exact)
        x2 = x * x
        s = x2 * c10
        s = (s + c9) * x2
        s = (s + c8) * x2
        s = (s + c7) * x2
        s = (s + c6) * x2
        s = (s + c5) * x2
        s = (s + c4) * x2
        s = (s + c3) * x2
        s = (s + c2) * x2
        s = (s + c1) * x2
        v = (s + 1.0) * x
        sin[k] = v
        cos[k] = math.sqrt(1.0 - v * v)


@numba.njit
def _sum_into(points, classes, positions, field_ptr, fields, units, coefficients, acc):
    """points[positions] += the fields' sum (``frame_plan._Sum``), nothing when every
    coefficient is 0. The rows come in classes, the rows of a class moved by the same fields:
    class g's rows are positions[classes[g]:classes[g + 1]], its fields fields[field_ptr[g]:
    field_ptr[g + 1]] in field order, and its units (fields, rows, 3) flat, class after class.
    Each row's total is 0 plus its fields' products in field order, as scipy's ``csr_matvec``
    summed them, added up field by field over the class's rows in ``acc`` (one contiguous loop a
    field); a field at 0 would add zero products, which leave a total as it is (a total that
    starts at +0 is never -0): it is skipped."""
    nonzero = False
    for j in range(len(coefficients)):
        nonzero = nonzero or coefficients[j] != 0.0
    if not nonzero:
        return
    flat = points.reshape(points.size)
    u = 0
    for g in range(len(classes) - 1):
        a, b = classes[g], classes[g + 1]
        n = 3 * (b - a)
        total = acc[:n]
        for k in range(n):
            total[k] = 0.0
        for f in range(field_ptr[g], field_ptr[g + 1]):
            c = coefficients[fields[f]]
            if c != 0.0:
                unit = units[u:u + n]
                for k in range(n):
                    total[k] += unit[k] * c
            u += n
        for r in range(b - a):
            p = 3 * positions[a + r]
            flat[p] += total[3 * r]
            flat[p + 1] += total[3 * r + 1]
            flat[p + 2] += total[3 * r + 2]


@_compiled
def frame(layout, angles, sums, program, head, scratch):
    """(V, 3) float64: the frame's points (module docstring).

    layout (per rig): rest (V, 3), rest_block (S, 3), the block's rows (S,); the head's turn
    (``FramePlan._head``): how it turns each row of the block (S,) (-2 not, -1 with the head,
    else by its own angle, that angle's index), the runs [start, stop) of the rows it turns
    wholly (H, 2) and of those it leaves (L, 2), its fading rows outside the block (F,) and
    their angles' indices (F,); the jaw's positions (J,), their angles' indices in its span
    (J,) and Rodrigues terms along, ortho, cross (J, 3) (``procedures.CompiledRig.jaw``); the
    lids' parts (4 + 1,) into their positions, centres (4, 3); the lifts' tags (2 + 1,) into
    positions and stretches, centres (2, 3); the eyeballs' tags (2 + 1,) into positions; the
    lips' positions (2,) and the closing's columns in the early sum (2, 3), -1 for none; the
    targets (T + 1,) into positions and deltas (N, 3). Positions are rows of the block.
    angles: the sources (2, A) (row 1 the lids' weights, which an opening lid turns by), spans'
    starts and ends (6 + 1,); per frame: each span's source row, then whether it turns (12,),
    its three factors (18,), the series' terms (0: numpy's sines given), its coefficients padded
    with zeros (11,), the given sin and cos (A,).
    sums: the early and the late sum (``_sum_into``: classes' starts (G + 1,), positions (R,),
    classes' field starts (G + 1,), fields (M,), units (3N,), the fields' coefficients (C,)).
    program: steps (2P,) (step, argument) and values (P,); eyes' turns (2, 3, 3), shifts (2, 3).
    head: whether it turns, its turn (3, 3), shift (3,), pivot (3,) and axis (3,).
    scratch: the calling thread's arrays, written over: a sum's class totals (3 max rows,),
    the angles' sines and cosines (A,) each and the block (S, 3) (``frame_plan``: reused frame
    after frame, warm in the cache and paged in, where fresh ones cost a tenth of the frame on a
    100k-vertex face).
    """
    (rest, rest_block, support, support_kind, full_runs, still_runs, fading, fading_angle,
     jaw_pos, jaw_angle, jaw_along, jaw_ortho, jaw_cross, lid_ptr, lid_pos, lid_centre,
     lift_ptr, lift_pos, lift_stretch, lift_centre, ball_ptr, ball_pos, lips, closing_cols,
     t_ptr, t_pos, t_delta) = layout
    sources, span_ptr, span_codes, span_factors, terms, coefficients, given_sin, given_cos = angles
    early_sum, late_sum = sums
    e_cls, e_pos, e_fptr, e_fld, e_val, early = early_sum
    l_cls, l_pos, l_fptr, l_fld, l_val, late = late_sum
    steps, values, eye_turn, eye_shift = program
    turns, turn, shift, pivot, axis = head
    acc, block = scratch[0], scratch[3]

    # 1. the angles, their sines and cosines
    if terms == 0:
        sin, cos = given_sin, given_cos
    else:
        sin, cos = scratch[1], scratch[2]
        for s in range(N_SPANS):
            if span_codes[N_SPANS + s]:
                _sines(sources[span_codes[s]], span_factors[3 * s], span_factors[3 * s + 1], span_factors[3 * s + 2],
                       sin, cos, span_ptr[s], span_ptr[s + 1], coefficients)

    # 2. the procedures, on the block of the rows they move
    block.reshape(block.size)[:] = rest_block.reshape(rest_block.size)   # (flat: a plain copy loop)
    gap0 = gap1 = gap2 = 0.0
    for step in range(len(values)):
        what, arg, value = steps[2 * step], steps[2 * step + 1], values[step]
        if what == JAW:
            base = span_ptr[JAW_SPAN]
            flat, along = block.reshape(block.size), jaw_along.reshape(jaw_along.size)
            ortho, cross = jaw_ortho.reshape(jaw_ortho.size), jaw_cross.reshape(jaw_cross.size)
            for k in range(len(jaw_pos)):
                p = 3 * jaw_pos[k]
                sn, cs = sin[base + jaw_angle[k]], cos[base + jaw_angle[k]]
                for d in range(3):
                    flat[p + d] = (ortho[3 * k + d] * cs + along[3 * k + d]) + cross[3 * k + d] * sn
        elif what == TARGET:
            for k in range(t_ptr[arg], t_ptr[arg + 1]):
                p = t_pos[k]
                for d in range(3):
                    block[p, d] += value * t_delta[k, d]
        elif what == GAP:   # the lower lip less the upper, before either moves
            gap0 = block[lips[1], 0] - block[lips[0], 0]
            gap1 = block[lips[1], 1] - block[lips[0], 1]
            gap2 = block[lips[1], 2] - block[lips[0], 2]
        elif what == CLOSE:
            early[closing_cols[arg, 0]] = value * gap0
            early[closing_cols[arg, 1]] = value * gap1
            early[closing_cols[arg, 2]] = value * gap2
        elif what == EARLY:
            _sum_into(block, e_cls, e_pos, e_fptr, e_fld, e_val, early, acc)
        elif what == LATE:
            _sum_into(block, l_cls, l_pos, l_fptr, l_fld, l_val, late, acc)
        elif what == LID:   # ``frame_plan``'s turn about the x axis through the eye's centre
            c0, c1, c2 = lid_centre[arg, 0], lid_centre[arg, 1], lid_centre[arg, 2]
            base = span_ptr[1 + arg] - lid_ptr[arg]
            for k in range(lid_ptr[arg], lid_ptr[arg + 1]):
                p = lid_pos[k]
                sn, cs = sin[base + k], cos[base + k]
                ry = block[p, 1] - c1
                rz = block[p, 2] - c2
                block[p, 0] = (block[p, 0] - c0) + c0
                block[p, 1] = (ry * cs + c1) - rz * sn
                block[p, 2] = (rz * cs + c2) + ry * sn
        elif what == LIFT:   # away from the turning axis by value x stretch
            c1, c2 = lift_centre[arg, 1], lift_centre[arg, 2]
            for k in range(lift_ptr[arg], lift_ptr[arg + 1]):
                p = lift_pos[k]
                f = value * lift_stretch[k]
                block[p, 1] += (block[p, 1] - c1) * f
                block[p, 2] += (block[p, 2] - c2) * f
        elif what == EYE:
            m = eye_turn[arg]
            for k in range(ball_ptr[arg], ball_ptr[arg + 1]):
                p = ball_pos[k]
                x, y, z = block[p, 0], block[p, 1], block[p, 2]
                for d in range(3):
                    block[p, d] = _dot3(m, d, x, y, z) + eye_shift[arg, d]
    # 3. the output: the rows of the block and the rest points, as the head moves them
    points = np.empty_like(rest)
    flat, src, blk = points.reshape(points.size), rest.reshape(rest.size), block.reshape(block.size)
    if not turns:
        flat[:] = src
        for j in range(len(support)):
            p = 3 * support[j]
            flat[p], flat[p + 1], flat[p + 2] = blk[3 * j], blk[3 * j + 1], blk[3 * j + 2]
        return points
    s0, s1, s2 = shift[0], shift[1], shift[2]
    m00, m01, m02, m10, m11, m12 = turn[0, 0], turn[0, 1], turn[0, 2], turn[1, 0], turn[1, 1], turn[1, 2]
    m20, m21, m22 = turn[2, 0], turn[2, 1], turn[2, 2]
    c0, c1, c2 = pivot[0], pivot[1], pivot[2]
    # [k k^T; [k]x] (6, 3) of the axis k, entry by entry as numpy formed it
    k0, k1, k2 = axis[0], axis[1], axis[2]
    p00, p01, p02, p10, p11, p12 = k0 * k0, k0 * k1, k0 * k2, k1 * k0, k1 * k1, k1 * k2
    p20, p21, p22, p30, p31, p32 = k2 * k0, k2 * k1, k2 * k2, 0.0, -k2, k1
    p40, p41, p42, p50, p51, p52 = k2, 0.0, -k0, -k1, k0, 0.0
    # every row the head turns wholly, run by run from the rest points (the block's rows
    # are written over below), and those it leaves
    for r in range(len(full_runs)):
        a, b = 3 * full_runs[r, 0], 3 * full_runs[r, 1]
        run, base = flat[a:b], src[a:b]   # views from 0: the loop vectorises
        for i in range(len(run) // 3):
            # the matrix's rows times (x, y, z), as BLAS sums them (``_dot3``)
            x, y, z = base[3 * i], base[3 * i + 1], base[3 * i + 2]
            run[3 * i] = _fma(m02, z, _fma(m01, y, m00 * x)) + s0
            run[3 * i + 1] = _fma(m12, z, _fma(m11, y, m10 * x)) + s1
            run[3 * i + 2] = _fma(m22, z, _fma(m21, y, m20 * x)) + s2
    for r in range(len(still_runs)):
        a, b = 3 * still_runs[r, 0], 3 * still_runs[r, 1]
        flat[a:b] = src[a:b]
    # the fading rows outside the block, each by its own angle, then the block's rows
    for k in range(len(fading)):
        p = 3 * fading[k]
        sn, cs = sin[fading_angle[k]], cos[fading_angle[k]]
        rx, ry, rz = src[p] - c0, src[p + 1] - c1, src[p + 2] - c2
        # Rodrigues about the axis through the pivot (``frame_plan``'s numpy turn before)
        a0 = _fma(p02, rz, _fma(p01, ry, p00 * rx))
        a1 = _fma(p12, rz, _fma(p11, ry, p10 * rx))
        a2 = _fma(p22, rz, _fma(p21, ry, p20 * rx))
        flat[p] = ((rx - a0) * cs + (a0 + c0)) + _fma(p32, rz, _fma(p31, ry, p30 * rx)) * sn
        flat[p + 1] = ((ry - a1) * cs + (a1 + c1)) + _fma(p42, rz, _fma(p41, ry, p40 * rx)) * sn
        flat[p + 2] = ((rz - a2) * cs + (a2 + c2)) + _fma(p52, rz, _fma(p51, ry, p50 * rx)) * sn
    for j in range(len(support)):
        p, how = 3 * support[j], support_kind[j]
        x, y, z = blk[3 * j], blk[3 * j + 1], blk[3 * j + 2]
        if how == -1:
            flat[p] = _fma(m02, z, _fma(m01, y, m00 * x)) + s0
            flat[p + 1] = _fma(m12, z, _fma(m11, y, m10 * x)) + s1
            flat[p + 2] = _fma(m22, z, _fma(m21, y, m20 * x)) + s2
        elif how >= 0:
            sn, cs = sin[how], cos[how]
            rx, ry, rz = x - c0, y - c1, z - c2
            a0 = _fma(p02, rz, _fma(p01, ry, p00 * rx))
            a1 = _fma(p12, rz, _fma(p11, ry, p10 * rx))
            a2 = _fma(p22, rz, _fma(p21, ry, p20 * rx))
            flat[p] = ((rx - a0) * cs + (a0 + c0)) + _fma(p32, rz, _fma(p31, ry, p30 * rx)) * sn
            flat[p + 1] = ((ry - a1) * cs + (a1 + c1)) + _fma(p42, rz, _fma(p41, ry, p40 * rx)) * sn
            flat[p + 2] = ((rz - a2) * cs + (a2 + c2)) + _fma(p52, rz, _fma(p51, ry, p50 * rx)) * sn
        else:
            flat[p], flat[p + 1], flat[p + 2] = x, y, z
    return points
