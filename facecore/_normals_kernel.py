"""The compiled vertex normals (numba) of ``mesh_normals``: this module imports numba, which
``mesh_normals`` loads on first use.

The arithmetic is ``topology.vertex_normals``'s, operation by operation in the same order (no
fastmath: no reassociation, no fused multiply-add), so the normals are the same bit for bit.
"""
from __future__ import annotations

import math

from ._kernels import _compiled


@_compiled
def vertex_normals(points, faces, sums, out):
    """out (V, 3) := the unit area-weighted normals of ``points`` (V, 3) on ``faces`` (F, 3),
    ``sums`` (V, 3) scratch: the faces' normals summed at their corners.

    Face f's normal n = u x w, u = b - a, w = c - a for its corners a, b, c, each component
    u_j w_k - u_k w_j as numpy's columns computed it. A corner's sum is 0 plus its faces'
    normals in the order of the faces, as the incidence matrix's product (scipy's
    ``csr_matvecs``, y += 1.0 x per entry) added them; a face that names a corner twice (or
    three times) was one entry of 2 (or 3) there, added once as 2 n. Each normal is then the
    sum over its length, sqrt((x x + y y) + z z), or (0, 0, 1) where that length is 0."""
    sums[:] = 0.0
    for f in range(faces.shape[0]):
        i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
        ax, ay, az = points[i0, 0], points[i0, 1], points[i0, 2]
        ux, uy, uz = points[i1, 0] - ax, points[i1, 1] - ay, points[i1, 2] - az
        wx, wy, wz = points[i2, 0] - ax, points[i2, 1] - ay, points[i2, 2] - az
        n0 = uy * wz - uz * wy
        n1 = uz * wx - ux * wz
        n2 = ux * wy - uy * wx
        if i0 != i1 and i0 != i2 and i1 != i2:
            sums[i0, 0] += n0
            sums[i0, 1] += n1
            sums[i0, 2] += n2
            sums[i1, 0] += n0
            sums[i1, 1] += n1
            sums[i1, 2] += n2
            sums[i2, 0] += n0
            sums[i2, 1] += n1
            sums[i2, 2] += n2
            continue
        # a degenerate face: each distinct corner once, weighted by how often it is named
        m = 1.0 + (i1 == i0) + (i2 == i0)
        sums[i0, 0] += m * n0
        sums[i0, 1] += m * n1
        sums[i0, 2] += m * n2
        if i1 != i0:
            m = 1.0 + (i2 == i1)
            sums[i1, 0] += m * n0
            sums[i1, 1] += m * n1
            sums[i1, 2] += m * n2
        if i2 != i0 and i2 != i1:
            sums[i2, 0] += n0
            sums[i2, 1] += n1
            sums[i2, 2] += n2
    for v in range(sums.shape[0]):
        x, y, z = sums[v, 0], sums[v, 1], sums[v, 2]
        length = x * x
        length += y * y
        length += z * z
        length = math.sqrt(length)
        if length == 0.0:
            out[v, 0] = 0.0
            out[v, 1] = 0.0
            out[v, 2] = 1.0
        else:
            out[v, 0] = x / length
            out[v, 1] = y / length
            out[v, 2] = z / length
