"""One frame of the rig as one compiled call (numba): ``frame_plan.FramePlan`` records the
frame's steps and ``frame`` runs them on the support's rows and writes the (V, 3) points.

``frame(layout, angles, sums, program, head)``:

1. the frame's per-row angles (the jaw's, the lids', the head's fading rows') and their sines
   and cosines, the series of ``turns._sin_cos`` to the given number of terms, span by span,
   each term one vectorised loop over a run of rows (or the sines numpy computed, ``terms`` 0);
2. the block (S, 3), the support's rest rows, changed by the program's steps in order: the
   jaw's turn, a shape target added, the lips' gap measured and their closing set, a sum of
   translation fields (a sparse product, row by row, each row's fields in order as scipy's
   ``csr_matvec`` added them), a lid's turn about the x axis, a lid's lift, an eye's turn;
3. one pass over the V rows: each row from the block (in the support) or the rest points,
   then as the head moves it: left (outside the head, or no head's turn), turned (the head at
   weight 1) or turned by its own angle (the fading rows).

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
# rows per run of the series: its terms are passes over a run that stays in the L1 cache
_RUN = 512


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
def _series(angles, sin, cos, start, stop, terms, coefficients):
    """sin and cos of angles[start:stop] into ``sin``, ``cos`` (``turns._sin_cos``'s series to
    ``terms`` terms, then cos = sqrt(1 - sin^2)), run by run, each step a loop over the run (on
    views from 0: indices that cannot be negative, so the loops vectorise)."""
    top = coefficients[terms - 1]
    for a in range(start, stop, _RUN):
        b = min(a + _RUN, stop)
        x, s, x2 = angles[a:b], sin[a:b], cos[a:b]   # x^2 kept in cos until the cosine
        n = b - a
        for k in range(n):
            x2[k] = x[k] * x[k]
            s[k] = x2[k] * top
        for j in range(terms - 2, 0, -1):
            c = coefficients[j]
            for k in range(n):
                s[k] = (s[k] + c) * x2[k]
        for k in range(n):
            v = (s[k] + 1.0) * x[k]
            s[k] = v
            x2[k] = math.sqrt(1.0 - v * v)


@numba.njit
def _sum_into(block, starts, fields, data, positions, coefficients):
    """block[positions] += the fields' sum (``frame_plan._Sum``), nothing when every
    coefficient is 0: row r of the sum is its entries starts[r]:starts[r + 1], each a field
    ``fields[k]`` and its (3,) unit displacement there ``data[k]``, in field order. Each row's
    total is 0 plus its fields' products in field order, as scipy's ``csr_matvec`` summed them
    field by field; a field at 0 (or a coordinate it leaves) adds a zero product, which leaves a
    total as it is (a total that starts at +0 is never -0), so it needs no test."""
    nonzero = False
    for j in range(len(coefficients)):
        nonzero = nonzero or coefficients[j] != 0.0
    if not nonzero:
        return
    flat, unit = block.reshape(block.size), data.reshape(data.size)   # flat: rows at constant offsets
    for r in range(len(positions)):
        t0 = t1 = t2 = 0.0
        for k in range(starts[r], starts[r + 1]):
            c = coefficients[fields[k]]
            t0 += unit[3 * k] * c
            t1 += unit[3 * k + 1] * c
            t2 += unit[3 * k + 2] * c
        p = 3 * positions[r]
        flat[p] += t0
        flat[p + 1] += t1
        flat[p + 2] += t2


@_compiled
def frame(layout, angles, sums, program, head, scratch):
    """(V, 3) float64: the frame's points (module docstring).

    layout (per rig): rest (V, 3), rest_block (S, 3); each row's position in the block (V,)
    (-1: not in it, from the rest points) and how the head's turn moves it (V,) (-2 not, -1
    with the head, else by its own angle, that angle's index); the jaw's positions (J,) and Rodrigues terms along, ortho,
    cross (J, 3) (``procedures.CompiledRig.jaw``); the lids' parts (4 + 1,) into their
    positions, centres (4, 3); the lifts' tags (2 + 1,) into positions and stretches, centres
    (2, 3); the eyeballs' tags (2 + 1,) into positions; the lips' positions (2,) and the
    closing's columns in the early sum (2, 3), -1 for none; the targets (T + 1,) into
    positions and deltas (N, 3).
    angles: the sources (2, A) (row 1 the lids' weights, which an opening lid turns by), spans'
    starts and ends (6 + 1,); per frame: each span's source row, whether it turns (6,), its
    three factors (6, 3), the series' terms (0: numpy's sines given), the given sin and cos (A,).
    sums: the early and the late sum: (rows' starts (R + 1,), their entries' fields (N,) and
    unit displacements (N, 3), the rows' positions (R,), the fields' coefficients (C,)).
    program: steps (P, 2) (step, argument) and values (P,); eyes' turns (2, 3, 3), shifts (2, 3).
    head: whether it turns, its turn (3, 3), shift (3,), pivot (3,), and [k k^T; [k]x] (6, 3)
    of its axis k.
    scratch: the calling thread's arrays, written over: the block (S, 3) and the angles, their
    sines and cosines (A,) each (``frame_plan``: reused frame after frame, warm in the cache
    and paged in, where fresh ones cost a tenth of the frame on a 100k-vertex face).
    """
    (rest, rest_block, local, kind, jaw_pos, jaw_along, jaw_ortho, jaw_cross,
     lid_ptr, lid_pos, lid_centre, lift_ptr, lift_pos, lift_stretch, lift_centre,
     ball_ptr, ball_pos, lips, closing_cols, t_ptr, t_pos, t_delta) = layout
    sources, span_ptr, span_source, span_on, span_factors, terms, coefficients, given_sin, given_cos = angles
    early_sum, late_sum = sums
    e_ptr, e_idx, e_val, e_pos, early = early_sum
    l_ptr, l_idx, l_val, l_pos, late = late_sum
    steps, values, eye_turn, eye_shift = program
    turns, turn, shift, pivot, parts = head

    # 1. the angles, their sines and cosines
    if terms == 0:
        sin, cos = given_sin, given_cos
    else:
        turned, sin, cos = scratch[1], scratch[2], scratch[3]
        for s in range(N_SPANS):
            if not span_on[s]:
                continue
            a, b = span_ptr[s], span_ptr[s + 1]
            src = sources[span_source[s]]
            f0, f1, f2 = span_factors[s, 0], span_factors[s, 1], span_factors[s, 2]
            for k in range(a, b):
                turned[k] = src[k] * f0 * f1 * f2   # (a factor of 1 is exact)
            _series(turned, sin, cos, a, b, terms, coefficients)

    # 2. the block
    block = scratch[0]
    block[...] = rest_block
    gap0 = gap1 = gap2 = 0.0
    for step in range(len(steps)):
        what, arg, value = steps[step, 0], steps[step, 1], values[step]
        if what == JAW:
            base = span_ptr[JAW_SPAN]
            blk, along = block.reshape(block.size), jaw_along.reshape(jaw_along.size)
            ortho, cross = jaw_ortho.reshape(jaw_ortho.size), jaw_cross.reshape(jaw_cross.size)
            for k in range(len(jaw_pos)):
                p = 3 * jaw_pos[k]
                sn, cs = sin[base + k], cos[base + k]
                for d in range(3):
                    blk[p + d] = (ortho[3 * k + d] * cs + along[3 * k + d]) + cross[3 * k + d] * sn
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
            _sum_into(block, e_ptr, e_idx, e_val, e_pos, early)
        elif what == LATE:
            _sum_into(block, l_ptr, l_idx, l_val, l_pos, late)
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

    # 3. the output, row by row (flat indices: the compiler keeps the row's three coordinates
    # at constant offsets): from the block (rows in the support) or the rest points, then as
    # the head moves it. One pass with a test per row cost half the pass run by run, whose
    # runs here average a dozen rows (the support and the head's kinds interleave)
    out = np.empty_like(rest)
    flat, src, blk = out.reshape(out.size), rest.reshape(rest.size), block.reshape(block.size)
    c0, c1, c2 = pivot[0], pivot[1], pivot[2]
    s0, s1, s2 = shift[0], shift[1], shift[2]
    m00, m01, m02, m10, m11, m12 = turn[0, 0], turn[0, 1], turn[0, 2], turn[1, 0], turn[1, 1], turn[1, 2]
    m20, m21, m22 = turn[2, 0], turn[2, 1], turn[2, 2]
    p00, p01, p02, p10, p11, p12 = parts[0, 0], parts[0, 1], parts[0, 2], parts[1, 0], parts[1, 1], parts[1, 2]
    p20, p21, p22, p30, p31, p32 = parts[2, 0], parts[2, 1], parts[2, 2], parts[3, 0], parts[3, 1], parts[3, 2]
    p40, p41, p42, p50, p51, p52 = parts[4, 0], parts[4, 1], parts[4, 2], parts[5, 0], parts[5, 1], parts[5, 2]
    for i in range(len(local)):
        j = local[i]
        if j >= 0:
            x, y, z = blk[3 * j], blk[3 * j + 1], blk[3 * j + 2]
        else:
            x, y, z = src[3 * i], src[3 * i + 1], src[3 * i + 2]
        how = kind[i] if turns else -2
        if how == -1:   # the matrix's rows times (x, y, z), as BLAS sums them (``_dot3``)
            flat[3 * i] = _fma(m02, z, _fma(m01, y, m00 * x)) + s0
            flat[3 * i + 1] = _fma(m12, z, _fma(m11, y, m10 * x)) + s1
            flat[3 * i + 2] = _fma(m22, z, _fma(m21, y, m20 * x)) + s2
        elif how >= 0:   # Rodrigues about the axis through the pivot (``frame_plan``'s numpy turn before)
            rx, ry, rz = x - c0, y - c1, z - c2
            a0 = _fma(p02, rz, _fma(p01, ry, p00 * rx))
            a1 = _fma(p12, rz, _fma(p11, ry, p10 * rx))
            a2 = _fma(p22, rz, _fma(p21, ry, p20 * rx))
            sn, cs = sin[how], cos[how]
            flat[3 * i] = ((rx - a0) * cs + (a0 + c0)) + _fma(p32, rz, _fma(p31, ry, p30 * rx)) * sn
            flat[3 * i + 1] = ((ry - a1) * cs + (a1 + c1)) + _fma(p42, rz, _fma(p41, ry, p40 * rx)) * sn
            flat[3 * i + 2] = ((rz - a2) * cs + (a2 + c2)) + _fma(p52, rz, _fma(p51, ry, p50 * rx)) * sn
        else:
            flat[3 * i] = x
            flat[3 * i + 1] = y
            flat[3 * i + 2] = z
    return out
