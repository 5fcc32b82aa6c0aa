"""Compiled kernels (numba): the local transformations' rows, the dense morph's blend and the
slicing's crossings, in single passes where numpy needs many whole-array passes or a call per
plane.

The arithmetic is numpy's, operation by operation and in the same order (no fastmath: no
reassociation, no fused multiply-add), and where numpy sums (a mean down a column, a cumulative
sum, the pairwise sum of a contiguous run) its order is reproduced, so the results are the
same bit for bit. What numpy does better stays in numpy: the ease's power (its own SIMD power)
and BLAS's products (whose rounding depends on where a block of rows begins).

Each kernel writes its row arithmetic out in full: shared inline helpers returning the row as a
tuple made the whole-mesh loops 2-3x slower (scale_to_plane and the variable translation at
100 %, measured), so the kernels look alike on purpose.

Transforms: every kernel writes all V rows of ``dst`` in one pass over ``src`` (V, 3): the rows
``rows`` (K = len(rows), sorted; all V rows when ``full``) moved, the others copied as they are.
One sequential pass costs about a copy; a copy followed by a rewrite of the scattered selected
rows cost half as much again (each selected row's cache line read and written twice). The
variable translation's first passes may read the K rows ``gathered`` into ``src`` (K, 3) in order.
``weights`` (K,) are the region's (read only when not ``hard``). The kernels that can overflow
return True when a coordinate they wrote is not finite (inf or NaN), where numpy's errstate
would have raised: the caller raises.

This module imports numba (half a second): ``transforms`` and ``interpolation.profiles`` load it
on their first call, so that importing facecore does not pay for it. Compiled code is cached
next to this file (``__pycache__``), else in the user's cache directory (~/.cache/numba); with
neither writable each process compiles again (a few seconds).
"""
from __future__ import annotations

import math

import numba
import numpy as np


def _compiled(function):
    """``function`` compiled lazily for the types of its first call, cached on disk when possible."""
    try:
        return numba.njit(cache=True, nogil=True, error_model="numpy")(function)
    except RuntimeError:  # no writable cache directory: compile in each process
        return numba.njit(nogil=True, error_model="numpy")(function)


@numba.njit(inline="always")
def _not_finite(x):
    """1 when x is inf or NaN, else 0 (x - x is NaN exactly then); summed as integers, which
    the compiler vectorises (a running boolean or a float sum would serialise the loop)."""
    return 1 if x - x != 0.0 else 0


@numba.njit(inline="always")
def _passes_through(full, rows, k, i):
    """True when row i is not one of the selected rows (the next of which is rows[k]): it is
    copied as it is."""
    return not full and (k == len(rows) or rows[k] != i)


@numba.njit(inline="always")
def _copy_row(src, dst, i):
    dst[i, 0] = src[i, 0]
    dst[i, 1] = src[i, 1]
    dst[i, 2] = src[i, 2]


@_compiled
def gather_rows(src, rows, out):
    """out[k] = src[rows[k]], (K, 3): twice as fast as ``np.take`` along rows on numpy 2.4."""
    for k in range(len(rows)):
        i = rows[k]
        out[k, 0] = src[i, 0]
        out[k, 1] = src[i, 1]
        out[k, 2] = src[i, 2]


@_compiled
def percentage_rows(src, rows, full, weights, hard, percent, target, scaled_target, dst):
    """v' = v (1 - p) + p R (hard: ``scaled_target`` = p R, every component added) or
    v' = v (1 - w p) + (w p) R (soft: a zero component of R adds nothing)."""
    bad = 0
    keep = 1.0 - percent
    k = 0
    for i in range(len(src)):
        if _passes_through(full, rows, k, i):
            _copy_row(src, dst, i)
            continue
        if hard:
            x = src[i, 0] * keep + scaled_target[0]
            y = src[i, 1] * keep + scaled_target[1]
            z = src[i, 2] * keep + scaled_target[2]
        else:
            amount = weights[k] * percent
            rest = 1.0 - amount
            x = src[i, 0] * rest
            y = src[i, 1] * rest
            z = src[i, 2] * rest
            if target[0] != 0:
                x += amount * target[0]
            if target[1] != 0:
                y += amount * target[1]
            if target[2] != 0:
                z += amount * target[2]
        dst[i, 0] = x
        dst[i, 1] = y
        dst[i, 2] = z
        bad += _not_finite(x) + _not_finite(y) + _not_finite(z)
        k += 1
    return bad > 0


@_compiled
def translate_rows(src, rows, full, weights, hard, step, dst):
    """v' = v + step (hard, every component added) or v' = v + w step (soft: a zero
    component of step adds nothing)."""
    bad = 0
    k = 0
    for i in range(len(src)):
        if _passes_through(full, rows, k, i):
            _copy_row(src, dst, i)
            continue
        x = src[i, 0]
        y = src[i, 1]
        z = src[i, 2]
        if hard:
            x += step[0]
            y += step[1]
            z += step[2]
        else:
            w = weights[k]
            if step[0] != 0:
                x += w * step[0]
            if step[1] != 0:
                y += w * step[1]
            if step[2] != 0:
                z += w * step[2]
        dst[i, 0] = x
        dst[i, 1] = y
        dst[i, 2] = z
        bad += _not_finite(x) + _not_finite(y) + _not_finite(z)
        k += 1
    return bad > 0


@_compiled
def plane_rows(src, rows, full, weights, hard, normal, level, factor, dst):
    """v' = v + a n, a = w (factor - 1) (((x n0 + y n1) + z n2) - level); a zero component of
    n adds nothing."""
    bad = 0
    stretch = factor - 1.0
    k = 0
    for i in range(len(src)):
        if _passes_through(full, rows, k, i):
            _copy_row(src, dst, i)
            continue
        x = src[i, 0]
        y = src[i, 1]
        z = src[i, 2]
        amount = x * normal[0]
        amount += y * normal[1]
        amount += z * normal[2]
        amount -= level
        amount *= stretch
        if not hard:
            amount *= weights[k]
        if normal[0] != 0:
            x += amount * normal[0]
        if normal[1] != 0:
            y += amount * normal[1]
        if normal[2] != 0:
            z += amount * normal[2]
        dst[i, 0] = x
        dst[i, 1] = y
        dst[i, 2] = z
        bad += _not_finite(amount) + _not_finite(x) + _not_finite(y) + _not_finite(z)
        k += 1
    return bad > 0


# variable translation -------------------------------------------------------------------------
# Its weights w = 1 - variation * ease(r / r_max) lie in [0, 1] once r_max is finite (r <= r_max
# by monotone rounding), so a finite r_max, a finite slope and a translation below 1e308 make
# every result finite: the caller checks those scalars and these kernels check nothing.
@_compiled
def largest_centred_square(src, rows, full, twice):
    """The largest s = (x - 2 c0) x + (y - 2 c1) y + (z - 2 c2) z of the rows (so that
    |v - c|^2 = s + |c|^2), -inf when there are none; two running maxima, so that the
    comparisons do not wait for each other (a maximum is exact in any order)."""
    n = len(src) if full else len(rows)
    m0 = m1 = -math.inf
    for k in range(n):
        i = k if full else rows[k]
        s = (src[i, 0] - twice[0]) * src[i, 0]
        s += (src[i, 1] - twice[1]) * src[i, 1]
        s += (src[i, 2] - twice[2]) * src[i, 2]
        if k & 1:
            m1 = max(m1, s)
        else:
            m0 = max(m0, s)
    return max(m0, m1)


@numba.njit(inline="always")
def _falloff(x, y, z, twice, cc, scale, root, variation):
    """The falloff's weight of the row (x, y, z): ``root`` (acceleration 0)
    w = 1 - variation * r / r_max, ``scale`` = r_max; else (acceleration 1, or r_max = 0 with
    ``scale`` 0) w = min(1 + k (s + |c|^2), 1), ``scale`` = k = -variation / r_max^2.
    r^2 = max(s + |c|^2, 0), as ``transforms`` computed it step by step."""
    w = (x - twice[0]) * x
    w += (y - twice[1]) * y
    w += (z - twice[2]) * z
    w += cc
    if root:
        if w < 0.0:   # np.maximum(w, 0): NaN stays NaN
            w = 0.0
        w = math.sqrt(w)
        w /= scale
        w *= -variation
        w += 1.0
    else:
        w *= scale
        w += 1.0
        if w > 1.0:   # np.minimum(w, 1): NaN stays NaN
            w = 1.0
    return w


@_compiled
def falloff_rows(src, weights, hard, twice, cc, scale, root, variation, t, dst):
    """Every row moved, v' = v + w t, w the ``_falloff`` weight times the region weight, in one
    pass."""
    for i in range(len(src)):
        x = src[i, 0]
        y = src[i, 1]
        z = src[i, 2]
        w = _falloff(x, y, z, twice, cc, scale, root, variation)
        if not hard:
            w *= weights[i]
        if t[0] != 0:
            x += w * t[0]
        if t[1] != 0:
            y += w * t[1]
        if t[2] != 0:
            z += w * t[2]
        dst[i, 0] = x
        dst[i, 1] = y
        dst[i, 2] = z


@_compiled
def falloff_weights(src, rows, contiguous, weights, hard, twice, cc, scale, root, variation, out):
    """(K,) into ``out``: the ``_falloff`` weight of each selected row (the first K rows of
    ``src`` when ``contiguous``, else its rows ``rows``), times the region weight. For a part of
    the mesh this tight loop runs before the walk (``translate_rows``), whose branch on the
    selected rows would otherwise stall on each weight."""
    for k in range(len(out)):
        i = k if contiguous else rows[k]
        w = _falloff(src[i, 0], src[i, 1], src[i, 2], twice, cc, scale, root, variation)
        if not hard:
            w *= weights[k]
        out[k] = w


@_compiled
def eased_bases(src, rows, full, gathered, twice, cc, r2_max, r_max, rising, out):
    """What the ease raises to a power, (K,) into ``out``: rising (acceleration > 0)
    r^2 / r_max^2, else 1 - r / r_max. numpy's own (vectorised) power follows."""
    n = len(src) if full else len(rows)
    for k in range(n):
        i = k if full or gathered else rows[k]
        x = (src[i, 0] - twice[0]) * src[i, 0]
        x += (src[i, 1] - twice[1]) * src[i, 1]
        x += (src[i, 2] - twice[2]) * src[i, 2]
        x += cc
        if x < 0.0:
            x = 0.0
        if rising:
            x /= r2_max
        else:
            x = math.sqrt(x)
            x /= r_max
            x = 1.0 - x
        out[k] = x


@_compiled
def eased_rows(src, rows, full, weights, hard, powers, falling, variation, t, dst):
    """v' = v + w t with w = 1 - variation * ease, the ease the (K,) ``powers`` (rising) or
    1 - ``powers`` (falling), times the region weight."""
    k = 0
    for i in range(len(src)):
        if _passes_through(full, rows, k, i):
            _copy_row(src, dst, i)
            continue
        x = src[i, 0]
        y = src[i, 1]
        z = src[i, 2]
        w = powers[k]
        if falling:
            w = 1.0 - w
        w *= -variation
        w += 1.0
        if not hard:
            w *= weights[k]
        if t[0] != 0:
            x += w * t[0]
        if t[1] != 0:
            y += w * t[1]
        if t[2] != 0:
            z += w * t[2]
        dst[i, 0] = x
        dst[i, 1] = y
        dst[i, 2] = z
        k += 1


# the dense morph ----------------------------------------------------------------------------
@_compiled
def lerp(start, delta, t, out):
    """out = delta t + start, element by element (flat arrays of one length): the product
    rounded, then the sum, as numpy's two passes give it, in one pass."""
    for i in range(len(out)):
        out[i] = delta[i] * t + start[i]


@_compiled
def lerp3(start1, delta1, out1, start2, delta2, out2, start3, delta3, out3, t):
    """``lerp`` of three flat arrays at one t in one call (an inbetween's points, colours and
    light): at an inbetween's size a call costs as much as a tenth of a blend."""
    for i in range(len(out1)):
        out1[i] = delta1[i] * t + start1[i]
    for i in range(len(out2)):
        out2[i] = delta2[i] * t + start2[i]
    for i in range(len(out3)):
        out3[i] = delta3[i] * t + start3[i]


@numba.njit(inline="always")
def _csr_times(indptr, indices, data, p, q, i):
    """Row i of q = A p for a CSR matrix A and (n, 3) p, summed from 0 in the row's stored order
    (scipy's ``csr_matvecs``)."""
    q0 = q1 = q2 = 0.0
    for e in range(indptr[i], indptr[i + 1]):
        j, a = indices[e], data[e]
        q0 += a * p[j, 0]
        q1 += a * p[j, 1]
        q2 += a * p[j, 2]
    q[i, 0], q[i, 1], q[i, 2] = q0, q1, q2


@_compiled
def conjugate_gradients(indptr, indices, data, inv_diag, rhs, x, limit, maxiter):
    """Jacobi-preconditioned block conjugate gradients for the SPD CSR matrix (``indptr``,
    ``indices``, ``data``; int64, int64, float64) and (n, 3) ``rhs``, from the guess ``x`` (n, 3),
    updated in place: stopped when every column's squared residual is at most ``limit`` (3,), or
    after ``maxiter`` iterations. numpy's steps (``correspondence.conjugate_gradients``'s former
    form) fused into three passes an iteration, each dot product summed in order as einsum does."""
    n, k = rhs.shape
    r, z, p, q = np.empty((n, k)), np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
    rz, rr, pq = np.zeros(k), np.zeros(k), np.zeros(k)
    for i in range(n):
        _csr_times(indptr, indices, data, x, q, i)
        for c in range(k):
            r[i, c] = rhs[i, c] - q[i, c]
            z[i, c] = inv_diag[i] * r[i, c]
            p[i, c] = z[i, c]
            rz[c] += r[i, c] * z[i, c]
            rr[c] += r[i, c] * r[i, c]
    for _ in range(maxiter):
        done = True
        for c in range(k):
            done = done and rr[c] <= limit[c]
        if done:
            break
        pq[:] = 0.0
        for i in range(n):
            _csr_times(indptr, indices, data, p, q, i)
            for c in range(k):
                pq[c] += p[i, c] * q[i, c]
        alpha = rz / np.where(pq != 0, pq, 1.0)
        rz_new = np.zeros(k)
        rr[:] = 0.0
        for i in range(n):
            for c in range(k):
                x[i, c] += alpha[c] * p[i, c]
                r[i, c] -= alpha[c] * q[i, c]
                z[i, c] = inv_diag[i] * r[i, c]
                rz_new[c] += r[i, c] * z[i, c]
                rr[c] += r[i, c] * r[i, c]
        beta = rz_new / np.where(rz != 0, rz, 1.0)
        for i in range(n):
            for c in range(k):
                p[i, c] = p[i, c] * beta[c] + z[i, c]
        rz[:] = rz_new


# profiles ---------------------------------------------------------------------------------------
@_compiled
def rank_chains(succ, pred, head, position, cycle):
    """Lay out a successor graph of N nodes, each with at most one successor and one
    predecessor (``succ``, ``pred`` (N,) int, -1 for none): linked lists and cycles. Writes
    each node's chain head, its distance from it and whether its chain is a cycle into
    ``head``, ``position`` (N,) int64 and ``cycle`` (N,) bool. A list starts at its node
    without a predecessor; a cycle is broken at its smallest node (nodes are visited in
    ascending order, so the first one met of a cycle is its smallest). One walk per chain:
    O(N), where pointer jumping in numpy took log2(N) passes over all nodes."""
    n = len(succ)
    head[:] = -1
    for v in range(n):
        if pred[v] < 0:
            u = v
            p = 0
            while u >= 0:
                head[u] = v
                position[u] = p
                cycle[u] = False
                p += 1
                u = succ[u]
    for v in range(n):
        if head[v] < 0:
            u = v
            p = 0
            while head[u] < 0:
                head[u] = v
                position[u] = p
                cycle[u] = True
                p += 1
                u = succ[u]


@_compiled
def cut_edges(edges, below, s, offsets, columns):
    """Where parallel planes cross the mesh's edges, as ``profiles.parallel_pieces`` computes
    it in numpy, in one pass. ``edges`` (E, 2); ``below`` (V,) how many of the sorted plane
    ``offsets`` (P,) lie at or below each vertex's height ``s`` (V,); ``columns`` (3, V) the
    points by coordinate. Edge e crosses the planes first[e] <= r < last[e] (its ends' counts).
    Nodes (one per crossing) are numbered by plane, then edge. Returns first, last (E,); run
    (E,), the position of edge e's first crossing among all crossings in edge order, and
    node_of, each crossing's node; plane_start (P + 1,) every plane's first node; the nodes'
    edges (N, 2), t (N,) = d0 / (d0 - d1) and points (N, 3) = (b - a) t + a."""
    n_edges = len(edges)
    n_planes = len(offsets)
    first = np.empty(n_edges, dtype=np.int64)
    last = np.empty(n_edges, dtype=np.int64)
    run = np.empty(n_edges, dtype=np.int64)
    per_plane = np.zeros(n_planes + 1, dtype=np.int64)
    total = 0
    for e in range(n_edges):
        b0 = below[edges[e, 0]]
        b1 = below[edges[e, 1]]
        lo = min(b0, b1)
        hi = max(b0, b1)
        first[e] = lo
        last[e] = hi
        run[e] = total
        total += hi - lo
        for r in range(lo, hi):
            per_plane[r + 1] += 1
    plane_start = np.cumsum(per_plane)
    filled = plane_start[:-1].copy()
    node_of = np.empty(total, dtype=np.int64)
    node_edges = np.empty((total, 2), dtype=edges.dtype)
    t = np.empty(total)
    points = np.empty((total, 3))
    for e in range(n_edges):
        v0 = edges[e, 0]
        v1 = edges[e, 1]
        for r in range(first[e], last[e]):
            node = filled[r]
            filled[r] += 1
            node_of[run[e] + r - first[e]] = node
            node_edges[node, 0] = v0
            node_edges[node, 1] = v1
            d0 = s[v0] - offsets[r]
            d1 = s[v1] - offsets[r]
            u = d0 / (d0 - d1)
            t[node] = u
            for j in range(3):
                a = columns[j, v0]
                points[node, j] = (columns[j, v1] - a) * u + a
    return first, last, run, node_of, plane_start, node_edges, t, points


@_compiled
def link_crossings(faces, face_edges, below, first, last, run, node_of, s, offsets, succ, pred):
    """Link the crossings through the triangles, as ``profiles`` did in numpy:
    every triangle between two planes' heights has two crossed edges there; it enters the
    positive side (s >= offset) through one and leaves through the other, in winding order
    (edge k of a triangle runs from its corner k). Writes succ[entry] = leave and
    pred[leave] = entry ((N,) int64, -1 elsewhere). Returns False when the winding is not
    consistent (a triangle both enters and leaves through its edges, or a node is entered or
    left twice): the caller then chains each plane as an undirected graph."""
    succ[:] = -1
    pred[:] = -1
    for f in range(len(faces)):
        c0 = below[faces[f, 0]]
        c1 = below[faces[f, 1]]
        c2 = below[faces[f, 2]]
        lo = min(min(c0, c1), c2)
        hi = max(max(c0, c1), c2)
        for r in range(lo, hi):
            k0 = -1
            k1 = -1
            crossed = 0
            for k in range(3):
                e = face_edges[f, k]
                if first[e] <= r and r < last[e]:
                    crossed += 1
                    if k0 < 0:
                        k0 = k
                    else:
                        k1 = k
            if crossed != 2:
                continue
            e0 = face_edges[f, k0]
            e1 = face_edges[f, k1]
            n0 = node_of[run[e0] + r - first[e0]]
            n1 = node_of[run[e1] + r - first[e1]]
            leaves0 = s[faces[f, k0]] >= offsets[r]
            leaves1 = s[faces[f, k1]] >= offsets[r]
            if leaves0 == leaves1:
                return False
            entry, leave = (n1, n0) if leaves0 else (n0, n1)
            if succ[entry] >= 0 or pred[leave] >= 0:
                return False
            succ[entry] = leave
            pred[leave] = entry
    return True


@_compiled
def segment_means(points, ends):
    """The mean row of each run of (N, 3) ``points`` ending at ``ends`` (S,) (run s is
    ends[s - 1]:ends[s], the first from 0; none empty), as numpy's ``points[a:b].mean(axis=0)``
    computes it: each column summed from its first row down, then divided by the count."""
    out = np.empty((len(ends), 3))
    a = 0
    for k in range(len(ends)):
        b = ends[k]
        s0 = points[a, 0]
        s1 = points[a, 1]
        s2 = points[a, 2]
        for i in range(a + 1, b):
            s0 += points[i, 0]
            s1 += points[i, 1]
            s2 += points[i, 2]
        count = b - a
        out[k, 0] = s0 / count
        out[k, 1] = s1 / count
        out[k, 2] = s2 / count
        a = b
    return out


@_compiled
def segment_totals(values, starts, counts):
    """The running sum's last value of each run values[starts[s]:starts[s] + counts[s]], as
    ``np.cumsum(run)[-1]`` gives it (added from the first value on); 0 for an empty run."""
    out = np.zeros(len(starts))
    for k in range(len(starts)):
        total = 0.0
        first = starts[k]
        for i in range(first, first + counts[k]):
            total = values[i] if i == first else total + values[i]
        out[k] = total
    return out


@_compiled
def _pairwise(values, first, n):
    """numpy's pairwise summation of values[first:first + n] (``np.add.reduce`` over a
    contiguous run): below 8 values one by one from 0, up to 128 in eight running sums, beyond
    that the two halves (the first a multiple of 8 long) summed apart."""
    if n < 8:
        total = 0.0
        for i in range(first, first + n):
            total += values[i]
        return total
    if n <= 128:
        r0, r1, r2, r3 = values[first], values[first + 1], values[first + 2], values[first + 3]
        r4, r5, r6, r7 = values[first + 4], values[first + 5], values[first + 6], values[first + 7]
        i = 8
        whole = n - n % 8
        while i < whole:
            j = first + i
            r0 += values[j]
            r1 += values[j + 1]
            r2 += values[j + 2]
            r3 += values[j + 3]
            r4 += values[j + 4]
            r5 += values[j + 5]
            r6 += values[j + 6]
            r7 += values[j + 7]
            i += 8
        total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            total += values[first + i]
            i += 1
        return total
    half = n // 2
    half -= half % 8
    return _pairwise(values, first, half) + _pairwise(values, first + half, n - half)


@_compiled
def segment_sums(values, starts, counts):
    """``values[starts[s]:starts[s] + counts[s]].sum()`` for every run s, bit for bit as numpy
    sums a contiguous run (0 plus its pairwise sum)."""
    out = np.empty(len(starts))
    for k in range(len(starts)):
        out[k] = 0.0 + _pairwise(values, starts[k], counts[k])
    return out
