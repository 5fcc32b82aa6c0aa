"""The parametric head generator: ``generate_face(**conformation) -> Actor``.

How a head is built
-------------------
1. The skin is parametrised over a disk: the crown is the disk's centre, the neck its rim,
   the polar angle ``theta`` the direction around the head (0 = the face, towards +Z).
   The radial coordinate is a conformal map of the head's meridian, so triangles keep
   their shape; a second Triangle pass refines them to an even size in 3D (finer on the
   face). The eye openings are holes of the disk and the mouth is a cut (an internal
   segment whose vertices are split between the upper and the lower lip).
2. Each disk point lies on a ring of the head at height ``y(alpha)``: a super-ellipse whose
   half-width, front and back depth follow a profile table scaled by the conformation;
   the front of the ring narrows towards the chin.
3. Facial features (nose, brow ridge, eye sockets, cheekbones, lips, chin, ears) are smooth
   bumps and grooves added along +Z (+X for the ears), weighted by how frontal a point is.
4. Eyeballs are separate spheres with a round iris and pupil; the eyelids hug them.
5. Colours, landmarks and named regions are computed from the same geometry.

Conventions: millimetres, +Y up, the face looks towards +Z, the actor's left is +X, the
sagittal plane is x = 0 (the head is exactly symmetric), y = 0 at the eye level.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import triangle

from .._lazy import lazy_callable
from ..actor import Actor
from ..animation.rig import auto_rig
from ..easing import smooth_between, smoothstep
from ..errors import FaceError
from ..regions import Region
from ..topology import mirror_map
from .conformation import Conformation

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
CubicSpline = lazy_callable("scipy.interpolate", "CubicSpline")
PchipInterpolator = lazy_callable("scipy.interpolate", "PchipInterpolator")

ALPHA_MAX = np.radians(172.0)   # polar angle of the neck's rim, from the crown
SUPER = 2.4                      # super-ellipse exponent of the head's rings (2 = ellipse)


# -- shape of the head -------------------------------------------------------------------
class HeadShape:
    """The head's rings and the facial features for one conformation."""

    def __init__(self, c: Conformation):
        self.c = c
        H, W, D = c.head_height, c.head_width, c.head_depth
        self.y_top = 0.47 * H
        self.y_chin = -0.53 * H
        self.y_nasion = 0.045 * H
        self.y_nose = self.y_nasion - c.nose_length           # base of the nose (subnasale)
        self.y_mouth = self.y_nose - 0.30 * (self.y_nose - self.y_chin)
        self.y_brow = 0.075 * H
        self.eye_x = c.eye_spacing / 2.0
        self.eye_width = 27.0 * c.eye_size
        self.eye_radius = self.eye_width / 2.0 / 0.88
        A, ZF, ZB = W / 2.0, 0.47 * D, 0.53 * D
        jaw, chin, neck = c.jaw_width, c.chin_width, c.neck_width
        # alpha (deg), y, half-width, front depth, back depth, front narrowing (1 = none)
        dome = np.radians(np.arange(0.0, 90.1, 10.0))
        y_eq = 0.13 * H
        rows = [(np.degrees(a), y_eq + (self.y_top - y_eq) * np.cos(a), A * np.sin(a),
                 ZF * np.sin(a) * (1 - 0.06 * (c.forehead_slope - 1) * np.cos(a)), ZB * np.sin(a), 1.0)
                for a in dome]
        rows += [
            (100, 0.035 * H, 0.985 * A, 0.975 * ZF, 0.97 * ZB, 0.99),
            (110, -0.06 * H, 0.95 * A, 0.955 * ZF, 0.92 * ZB, 0.97),
            (120, -0.165 * H, 0.90 * A, 0.935 * ZF, 0.84 * ZB, 0.92),
            (130, -0.27 * H, (0.70 + 0.12 * jaw) * A, 0.91 * ZF, 0.73 * ZB, 0.82),
            (140, -0.38 * H, (0.58 + 0.12 * jaw) * A, 0.86 * ZF, 0.62 * ZB, 0.60 * chin),
            (147, -0.475 * H, 0.66 * A * neck, 0.76 * ZF, 0.56 * ZB, 0.42 * chin),
            (153, -0.535 * H, 0.68 * A * neck, 0.58 * ZF, 0.54 * ZB, 0.55),
            (159, -0.585 * H, 0.66 * A * neck, 0.47 * ZF, 0.53 * ZB, 0.80),
            (166, -0.68 * H, 0.64 * A * neck, 0.45 * ZF, 0.54 * ZB, 0.95),
            (172, -0.76 * H, 0.67 * A * neck, 0.46 * ZF, 0.56 * ZB, 1.0),
        ]
        table = np.array(rows, dtype=float)
        alpha = np.radians(table[:, 0])
        self._y = CubicSpline(alpha, table[:, 1], bc_type=((1, 0.0), "not-a-knot"))
        self._ring = PchipInterpolator(alpha, table[:, 2:6], axis=0)
        # conformal radial coordinate: rho = exp(integral ds / r), r the ring's mean radius
        a_dense = np.linspace(1e-3, ALPHA_MAX, 4000)
        ring = self._ring(a_dense)
        r = 0.5 * (ring[:, 0] + 0.5 * (ring[:, 1] + ring[:, 2]))
        ds = np.hypot(np.gradient(self._y(a_dense), a_dense), np.gradient(r, a_dense))
        log_rho = np.cumsum(ds / r * np.gradient(a_dense))
        log_rho += np.log(a_dense[0]) - log_rho[0]
        rho = np.exp(log_rho)
        self.rho_max = float(rho[-1])
        self._alpha_of_rho = PchipInterpolator(rho / self.rho_max, a_dense)
        self._rho_of_alpha = PchipInterpolator(a_dense, rho / self.rho_max)
        y_dense = self._y(a_dense)
        self._alpha_of_y = PchipInterpolator(y_dense[::-1], a_dense[::-1])

    # param disk <-> (alpha, theta) <-> base surface ---------------------------------------
    def disk_to_angles(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """q : (N, 2) disk points (unit radius) -> alpha (N,), theta (N,)."""
        rho = np.hypot(q[:, 0], q[:, 1])
        return self._alpha_of_rho(np.clip(rho, 0.0, 1.0)), np.arctan2(q[:, 0], q[:, 1])

    def angles_to_disk(self, alpha, theta) -> np.ndarray:
        """(N, 2) points of the parameter disk for angles ``alpha`` (N,) from the crown and
        ``theta`` (N,) round the head, in radians."""
        rho = self._rho_of_alpha(np.clip(alpha, 1e-3, ALPHA_MAX))
        return np.stack([rho * np.sin(theta), rho * np.cos(theta)], axis=1)

    def base_surface(self, alpha, theta) -> np.ndarray:
        """(N, 3) points of the plain head (rings only, no features)."""
        ring = self._ring(alpha)
        half_width, front, back, narrowing = ring.T
        s, c = np.sin(theta), np.cos(theta)
        e = 2.0 / SUPER
        sx = np.sign(s) * np.abs(s) ** e
        cz = np.sign(c) * np.abs(c) ** e
        frontal = np.clip(c, 0.0, 1.0)
        width = half_width * (1.0 - (1.0 - narrowing) * frontal ** 1.5)
        depth = back + (front - back) * (1.0 + c) / 2.0
        return np.stack([width * sx, self._y(alpha), depth * cz], axis=1)

    def front_to_disk(self, xy: np.ndarray) -> np.ndarray:
        """Disk points of the base surface at front coordinates (x, y) on the face side."""
        alpha = self._alpha_of_y(xy[:, 1])
        theta = np.zeros(len(xy))
        for _ in range(30):  # Newton on x(theta) = target at fixed alpha (a handful of points)
            p = self.base_surface(alpha, theta)[:, 0]
            dp = (self.base_surface(alpha, theta + 1e-5)[:, 0] - p) / 1e-5
            theta = theta - (p - xy[:, 0]) / np.where(np.abs(dp) > 1e-9, dp, 1e-9)
        return self.angles_to_disk(alpha, theta)

    # features ------------------------------------------------------------------------------
    def eye_outline(self, side: float, count: int = 48) -> np.ndarray:
        """(count, 2) front (x, y) of one eye opening: upper lid inner->outer, lower back."""
        c = self.c
        half = self.eye_width / 2.0
        cx = side * self.eye_x
        inner = np.array([cx - side * half * 0.96, -0.6])
        outer = np.array([cx + side * half, -0.6 + c.eye_tilt])
        s = np.linspace(0.0, 1.0, count // 2 + 1)
        base = inner[None, :] + s[:, None] * (outer - inner)[None, :]
        up = 0.36 * self.eye_width * np.sin(np.pi * s ** 0.85) ** 0.9
        low = 0.20 * self.eye_width * np.sin(np.pi * s ** 1.1)
        upper = base + np.c_[np.zeros_like(s), up]
        lower = (base - np.c_[np.zeros_like(s), low])[-2:0:-1]
        return np.vstack([upper, lower])

    def eye_center(self, side: float) -> np.ndarray:
        """(3,) centre of an eyeball: its front sits just behind the eyelid opening."""
        cx = side * self.eye_x
        y = -0.6 + self.c.eye_tilt / 2 + 0.06 * self.eye_width
        z_face = self.depth_at(np.array([[cx, y]]), with_lids=False)[0]
        return np.array([cx, y, z_face - self.eye_radius + 2.5])

    def mouth_line(self, count: int = 25) -> np.ndarray:
        """(count, 2) front (x, y) of the closed lips' meeting line, right corner to left."""
        half = self.c.mouth_width / 2.0
        x = np.linspace(-half, half, count)
        y = self.y_mouth + 1.2 * (1 - (x / half) ** 2) - 0.8 * (x / half) ** 2
        return np.c_[x, y]

    def features(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(N,) forward displacement of the face's features at front coordinates x, y."""
        c = self.c

        def bump(x0, y0, sx, sy, height):
            return height * np.exp(-0.5 * (((x - x0) / sx) ** 2 + ((y - y0) / sy) ** 2))

        def pair(x0, y0, sx, sy, height):
            return bump(x0, y0, sx, sy, height) + bump(-x0, y0, sx, sy, height)

        dz = np.zeros_like(x)
        # nose: a ridge whose projection rises from the bridge to the tip
        yn, ys = self.y_nasion, self.y_nose
        length = yn - ys
        t = (yn - y) / length  # 0 at the nasion, 1 at the base
        ridge_y = np.array([-0.15, 0.0, 0.25, 0.55, 0.78, 0.88, 0.95, 1.0, 1.08, 1.2])
        ridge_p = np.array([0.0, 0.10 * c.nose_bridge, 0.26 * c.nose_bridge + 0.05, 0.55, 0.86, 1.0,
                            0.92, 0.55, 0.12, 0.0])
        projection = PchipInterpolator(ridge_y, ridge_p, extrapolate=False)(t)
        projection = np.nan_to_num(projection) * c.nose_projection
        width_y = np.array([-0.15, 0.0, 0.4, 0.8, 0.92, 1.0, 1.2])
        width_w = np.array([9.0, 7.0, 7.5, 9.5, 10.5, 9.0, 8.0]) * (c.nose_width / 34.0) ** 0.5
        sigma = PchipInterpolator(width_y, width_w)(np.clip(t, -0.15, 1.2))
        dz += projection * np.exp(-0.5 * (x / sigma) ** 2) ** 1.4
        # nostril wings
        wing_x = 0.36 * c.nose_width
        dz += pair(wing_x, ys + 5.0, 6.5, 6.0, 8.5)
        dz -= pair(wing_x + 7.5, ys + 5.0, 2.5, 6.0, 2.5)   # alar crease
        # brow ridge and forehead
        dz += c.brow_ridge * bump(0.0, self.y_brow, 38.0, 7.0, 4.5)
        dz += c.brow_ridge * pair(self.eye_x, self.y_brow + 1.0, 14.0, 5.5, 3.0)
        dz += pair(24.0, 0.25 * c.head_height, 18.0, 18.0, 2.0)
        dz -= pair(0.44 * c.head_width, 0.09 * c.head_height, 12.0, 16.0, 4.0)   # temples
        # eye sockets (the lids are fitted to the eyeballs separately)
        dz -= pair(self.eye_x, 0.5, 15.0, 10.0, 9.0 * c.eye_size ** 0.5)
        dz -= bump(0.0, 0.0, 6.0, 9.0, 2.0)
        # cheekbones and cheeks
        dz += c.cheekbones * pair(0.78 * self.eye_x + 20.0, -0.09 * c.head_height, 13.0, 9.0, 6.5)
        dz += c.cheek_fullness * pair(36.0, self.y_mouth + 16.0, 15.0, 16.0, 3.5)
        dz -= pair(30.0, self.y_nose - 4.0, 7.0, 12.0, 2.0) * 0.6            # nasolabial fold
        # mouth: muzzle, lips, groove, philtrum, chin
        ym, half = self.y_mouth, c.mouth_width / 2.0
        dz += bump(0.0, ym + 2.0, 0.65 * c.mouth_width, 20.0, 9.0)
        taper = np.clip(1.0 - (x / (half + 2.0)) ** 2, 0.0, 1.0) ** 0.6
        up_h, low_h = 7.0 * c.upper_lip, 9.0 * c.lower_lip
        dz += taper * 4.0 * c.upper_lip * np.exp(-0.5 * ((y - ym - 0.55 * up_h) / (0.38 * up_h)) ** 2)
        dz += taper * 4.5 * c.lower_lip * np.exp(-0.5 * ((y - ym + 0.5 * low_h) / (0.4 * low_h)) ** 2)
        dz -= taper * 1.2 * np.exp(-0.5 * ((y - ym) / 0.9) ** 2)
        dz -= pair(half + 2.0, ym, 2.5, 3.0, 2.0)                               # mouth corners
        dz -= bump(0.0, ys - 0.45 * (ys - ym), 3.0, 6.0, 1.0)                    # philtrum
        dz -= bump(0.0, ym - low_h - 5.0, 16.0, 3.5, 2.5)                       # below the lower lip
        y_chin = self.y_chin + 14.0
        dz += c.chin_prominence * bump(0.0, y_chin, 15.0 * c.chin_width, 10.0, 6.0)
        return dz

    def eyelid_fit(self, x, y, z, frontal) -> np.ndarray:
        """Pull skin near each eye opening onto its eyeball, so the lids hug the eyes."""
        for side in (-1.0, 1.0):
            center = self.eye_center(side)
            outline = self.eye_outline(side)
            mid = outline.mean(axis=0)
            # distance in the front plane to the opening, approximated by a scaled ellipse
            half_w = 0.5 * (outline[:, 0].max() - outline[:, 0].min())
            half_h = 0.5 * (outline[:, 1].max() - outline[:, 1].min())
            u = (x - mid[0]) / (half_w + 8.0)
            w = (y - mid[1]) / (half_h + 7.0)
            g = np.clip(1.0 - np.sqrt(u * u + w * w), 0.0, 1.0)
            g = smoothstep(g) * frontal
            lid_r = self.eye_radius + 1.0
            d2 = (x - center[0]) ** 2 + (y - center[1]) ** 2
            z_eye = center[2] + np.sqrt(np.maximum(lid_r ** 2 - d2, 0.0))
            z = np.where(g > 0, (1.0 - g) * z + g * np.maximum(z_eye, z - 12.0), z)
        return z

    def depth_at(self, xy: np.ndarray, with_lids: bool = True) -> np.ndarray:
        """z of the finished face at front coordinates (x, y) (a few points)."""
        q = self.front_to_disk(xy)
        return self.embed(q, with_lids=with_lids)[:, 2]

    def embed(self, q: np.ndarray, with_lids: bool = True) -> np.ndarray:
        """(N, 2) disk points -> (N, 3) skin points with every feature."""
        alpha, theta = self.disk_to_angles(q)
        p = self.base_surface(alpha, theta)
        x, y = p[:, 0], p[:, 1]
        c = np.cos(theta)
        frontal = np.clip((c - 0.25) / 0.55, 0.0, 1.0)
        frontal = smoothstep(frontal)
        p[:, 2] += frontal * self.features(x, y)
        # ears: flaps standing out of the sides, a little behind the middle
        side = np.clip(np.abs(np.sin(theta)), 0.0, 1.0) ** 6
        ear = self.c.ear_size * side * np.exp(-0.5 * (((y + 0.04 * self.c.head_height) / 19.0) ** 2
                                                      + ((p[:, 2] + 8.0) / 11.0) ** 2))
        p[:, 0] += np.sign(x) * 15.0 * ear
        if with_lids:
            p[:, 2] = self.eyelid_fit(x, y, p[:, 2], frontal)
        return p


# -- meshing ---------------------------------------------------------------------------------
def _loop_segments(start: int, count: int) -> np.ndarray:
    i = np.arange(count)
    return np.c_[start + i, start + (i + 1) % count]


def _triangulate_disk(shape: HeadShape, target_vertices: int):
    """Triangulate the parameter disk: holes for the eyes, a cut for the mouth.

    Only the right half (x <= 0) is meshed; the left is its exact mirror image, so every
    vertex has a mirror partner and the midline vertices lie exactly on x = 0.
    """
    def on_midline(q):
        q = np.array(q, dtype=float)
        q[[0, -1], 0] = 0.0
        return q

    t = np.linspace(np.pi, 2 * np.pi, 129)
    rim = on_midline(np.c_[np.sin(t), np.cos(t)])
    eye = shape.front_to_disk(shape.eye_outline(-1.0))
    mouth_xy = shape.mouth_line(25)[:13]
    mouth_xy[-1, 0] = 0.0
    mouth = shape.front_to_disk(mouth_xy)
    mouth[-1, 0] = 0.0
    c = shape.c
    ang = np.linspace(np.pi, 2 * np.pi, 49)
    top, bottom = shape.y_top * 0.55, shape.y_chin - 6.0
    face_xy = np.c_[0.40 * c.head_width * np.sin(ang), 0.5 * (top + bottom) - 0.5 * (top - bottom) * np.cos(ang)]
    face_xy[[0, -1], 0] = 0.0
    face = on_midline(shape.front_to_disk(face_xy))
    parts = [rim, eye, mouth, face]
    starts = np.cumsum([0] + [len(p) for p in parts])
    r0, e0, m0, f0 = starts[:4]
    chain = lambda s0, k: np.c_[s0 + np.arange(k - 1), s0 + np.arange(1, k)]
    segments = [chain(r0, len(rim)), _loop_segments(e0, len(eye)), chain(m0, len(mouth)), chain(f0, len(face))]
    markers = [np.full(len(rim) - 1, 1), np.full(len(eye), 3), np.full(len(mouth) - 1, 2), np.full(len(face) - 1, 5)]
    # the midline: from the front of the rim to its back through the points that lie on it
    on_line = np.array([m0 + len(mouth) - 1, f0, f0 + len(face) - 1])
    vertices = np.vstack(parts)
    on_line = on_line[np.argsort(-vertices[on_line, 1])]
    midline = np.r_[r0 + len(rim) - 1, on_line, r0]
    segments.append(np.c_[midline[:-1], midline[1:]])
    markers.append(np.full(len(midline) - 1, 6))
    inside_face = shape.front_to_disk(np.array([[-5.0, shape.y_nose - 4]]))[0]
    geometry = dict(vertices=vertices, segments=np.vstack(segments),
                    segment_markers=np.concatenate(markers)[:, None],
                    holes=shape.front_to_disk(shape.eye_outline(-1.0).mean(axis=0, keepdims=True)),
                    regions=np.array([[*inside_face, 1, 0], [-0.05, -0.05, 2, 0]]))
    first = triangle.triangulate(geometry, "pq28a0.002A")
    # second pass: even 3D triangle sizes (the disk map is conformal, not equal-area)
    face_factor = 0.33
    region = first["triangle_attributes"][:, 0]
    tri3 = _triangle_areas_3d(shape, first)
    tri2 = _triangle_areas_2d(first)
    face_area = tri3[region == 1].sum()
    rest_area = tri3.sum() - face_area
    # a half mesh: vertices ~ triangles / 2, and the mirror doubles them
    target = 2.0 * (face_area / face_factor + rest_area) / target_vertices
    wanted = np.where(region == 1, target * face_factor, target)
    first["triangle_max_area"] = tri2 * wanted / np.maximum(tri3, 1e-9)
    return _mirror_half(triangle.triangulate(first, "rpq28aA"))


def _mirror_half(half: dict) -> dict:
    """The whole disk mesh from its x <= 0 half: vertices on x = 0 are shared."""
    q, tris = half["vertices"], half["triangles"]
    markers = half["vertex_markers"].ravel()
    mid = q[:, 0] == 0.0
    twin = np.arange(len(q))
    twin[~mid] = len(q) + np.arange(int((~mid).sum()))
    mirrored = q[~mid] * np.array([-1.0, 1.0])
    return {"vertices": np.vstack([q, mirrored]),
            "triangles": np.vstack([tris, twin[tris][:, ::-1]]),
            "vertex_markers": np.r_[markers, markers[~mid]]}


def _triangle_areas_2d(mesh) -> np.ndarray:
    v, f = mesh["vertices"], mesh["triangles"]
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _triangle_areas_3d(shape: HeadShape, mesh) -> np.ndarray:
    p = shape.embed(mesh["vertices"], with_lids=False)
    f = mesh["triangles"]
    return 0.5 * np.linalg.norm(np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]), axis=1)


def _split_mouth(shape: HeadShape, mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Duplicate the vertices of the mouth cut so the lips can part.

    Returns the (V', 2) disk points, the (F, 3) triangles, and (2, K) index pairs of
    (upper lip vertex, lower lip vertex) along the cut (corners excluded).
    """
    q, tris = mesh["vertices"], mesh["triangles"].copy()
    on_cut = mesh["vertex_markers"].ravel() == 2
    front = shape.base_surface(*shape.disk_to_angles(q))
    cut = np.flatnonzero(on_cut)
    ends = cut[[np.argmin(front[cut, 0]), np.argmax(front[cut, 0])]]
    cut = np.setdiff1d(cut, ends)
    line = shape.mouth_line(200)
    centroid = front[tris].mean(axis=1)
    below = centroid[:, 1] < np.interp(centroid[:, 0], line[:, 0], line[:, 1])
    duplicate = np.full(len(q), -1)
    duplicate[cut] = len(q) + np.arange(len(cut))
    lower_tris = tris[below]
    remap = duplicate[lower_tris]
    tris[below] = np.where(remap >= 0, remap, lower_tris)
    return np.vstack([q, q[cut]]), tris, np.vstack([cut, duplicate[cut]])


def _eyeball(center: np.ndarray, radius: float, iris_angle: float, pupil_angle: float,
             segments: int = 28) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A sphere looking down +Z with rings exactly on the iris and pupil edges.

    Returns points (N, 3), triangles (F, 3) and the polar angle of each point (N,).
    """
    rings = np.unique(np.r_[np.linspace(0, np.pi, 15)[1:-1], pupil_angle, iris_angle,
                            np.linspace(0, iris_angle, 5)[1:-1], iris_angle + 0.08])
    az = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    polar = np.repeat(rings, segments)
    azim = np.tile(az, len(rings))
    pts = np.stack([np.sin(polar) * np.cos(azim), np.sin(polar) * np.sin(azim), np.cos(polar)], axis=1)
    pts = np.vstack([[0, 0, 1], pts, [0, 0, -1]])
    polar = np.r_[0.0, polar, np.pi]
    nr = len(rings)
    ring = lambda k: 1 + k * segments + np.arange(segments)
    nxt = lambda idx: np.roll(idx, -1)
    faces = [np.c_[np.zeros(segments, int), ring(0), nxt(ring(0))]]
    for k in range(nr - 1):
        a, b = ring(k), ring(k + 1)
        faces += [np.c_[a, b, nxt(b)], np.c_[a, nxt(b), nxt(a)]]
    last = len(pts) - 1
    faces.append(np.c_[ring(nr - 1), np.full(segments, last), nxt(ring(nr - 1))])
    return center + radius * pts, np.vstack(faces), polar


TEETH_COLOR = (0.93, 0.90, 0.82)
SOCKET_COLOR = (0.42, 0.10, 0.10)


def _tooth_arch(half_width: float, z_front: float, y_edge, height: float, depth: float = 9.0,
                thickness: float = 4.0, count: int = 17) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One row of teeth as a closed slab bent round an arch: ``count`` (odd: one on the
    midline) sections of 4 corners (front edge, front root, back root, back edge), x from
    -half_width to half_width, the arch ``depth`` mm further back at its ends than at z_front;
    the biting edge at y = y_edge(x) (a callable), the roots ``height`` mm away (negative:
    downwards). Returns
    points (4 count, 3), quads split into triangles (F, 3) facing out, and the arch parameter
    s in [-1, 1] of each point."""
    s = np.linspace(-1.0, 1.0, count)
    x = half_width * s
    z = z_front - depth * s ** 2
    slope = -2 * depth * s / half_width            # dz/dx along the arch: the slab's back is along its normal
    inward = np.stack([slope, -np.ones(count)], axis=1) / np.sqrt(1 + slope ** 2)[:, None]   # (dx, dz) backwards
    ring = []
    edge = y_edge(x)
    for dy, back in ((0.0, 0.0), (height, 0.0), (height, 1.0), (0.0, 1.0)):
        ring.append(np.stack([x + back * thickness * inward[:, 0], edge + dy, z + back * thickness * inward[:, 1]],
                             axis=1))
    points = np.concatenate(ring)                  # corner k of section i is k * count + i
    idx = lambda k, i: k * count + i
    i = np.arange(count - 1)
    faces = []
    for k in range(4):
        a, b = idx(k, i), idx((k + 1) % 4, i)
        faces += [np.stack([a, a + 1, b + 1], axis=1), np.stack([a, b + 1, b], axis=1)]
    first, last = 0, count - 1                     # the slab's two ends, wound opposite ways
    faces += [np.array([[idx(0, first), idx(1, first), idx(2, first)], [idx(0, first), idx(2, first), idx(3, first)]]),
              np.array([[idx(0, last), idx(2, last), idx(1, last)], [idx(0, last), idx(3, last), idx(2, last)]])]
    return points, np.concatenate(faces), np.tile(s, 4)


def _mouth_inside(shape: HeadShape) -> dict:
    """The inside of the generated mouth (``mouth_inside`` on its lips' line)."""
    ym = shape.y_mouth
    z_lip = shape.depth_at(np.array([[0.0, ym]]), with_lids=False)[0]
    return mouth_inside(shape.c.mouth_width / 2.0, shape.mouth_line(101), ym, z_lip)


def mouth_inside(half: float, line: np.ndarray, y_mouth: float, z_lip: float, arch: float = 0.72,
                 arch_depth: float = 9.0, edges=(-2.5, -3.5)) -> dict:
    """The inside of a mouth, seen when the lips part: a socket (a closed ellipsoid bag behind
    the lips, dark red going to near black at the back) and the upper and lower teeth (two
    slabs bent round an arch, off-white, greyer towards the back), all inside the head. Without
    them an open mouth showed the inside of the head's skin, a black slot.

    half : mm, half the mouth's width; line : (N, 2) x, y of the closed lips' meeting line,
    right corner to left (x increasing); y_mouth : mm, the mouth's level (the socket's centre
    lies 3 mm below it); z_lip : mm, the front of the lips on the midline; arch : the upper
    row's half width, a share of ``half``; arch_depth : mm, how much further back the rows'
    ends are than their middle; edges : mm, the upper and lower rows' biting edges above the
    lips' line (below it: negative).
    Returns {part: (points (N, 3), faces (F, 3) facing out, colours (N, 3))}."""
    radii = np.array([half + 2.0, 16.0, 22.0])
    centre = np.array([0.0, y_mouth - 3.0, z_lip - 6.0 - radii[2]])
    unit, faces, _ = _eyeball(np.zeros(3), 1.0, np.radians(60.0), np.radians(30.0), segments=20)
    bag = centre + unit * radii
    front = (bag[:, 2] - (centre[2] - radii[2])) / (2 * radii[2])     # 0 at the back, 1 at the front
    socket_rgb = np.asarray(SOCKET_COLOR) * (0.05 + 0.95 * front[:, None] ** 1.5)
    parts = {"mouth_socket": (bag, _outward(bag, faces, centre), socket_rgb)}
    arch = arch * half
    # the biting edges follow the lips' meeting line, the upper row showing 2.5 mm below
    # the upper lip when the lips part (by default)
    along = lambda offset: (lambda x: np.interp(x, line[:, 0], line[:, 1]) + offset)
    for name, y_edge, height, z_front, width in (("upper_teeth", along(edges[0]), 9.5, z_lip - 4.5, arch),
                                                 ("lower_teeth", along(edges[1]), -6.0, z_lip - 6.0, 0.94 * arch)):
        pts, fcs, s = _tooth_arch(width, z_front, y_edge, height, depth=arch_depth)
        rgb = np.asarray(TEETH_COLOR) * (1 - 0.55 * s[:, None] ** 2)
        parts[name] = (pts, _outward(pts, fcs, pts.mean(axis=0) + np.array([0.0, 0.0, -20.0])), rgb)
    return parts


TONGUE_COLOR = (0.80, 0.42, 0.44)


def tongue(tip: np.ndarray, radii) -> tuple[np.ndarray, np.ndarray]:
    """A tongue: a flattened ellipsoid lying back from its ``tip`` (3,), its front-most point,
    with ``radii`` (3,) mm (half its width, half its thickness, half its length). Returns
    points (N, 3) and triangles (F, 3) facing out."""
    radii = np.asarray(radii, dtype=float)
    centre = np.asarray(tip, dtype=float) - np.array([0.0, 0.0, radii[2]])
    unit, faces, _ = _eyeball(np.zeros(3), 1.0, np.radians(60.0), np.radians(30.0), segments=20)
    points = centre + unit * radii
    return points, _outward(points, faces, centre)


def _outward(points: np.ndarray, faces: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Flip the winding if the triangles face ``inside``."""
    tri = points[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    if np.einsum("ij,ij->", normal, tri.mean(axis=1) - inside) < 0:
        return faces[:, ::-1].copy()
    return faces


# -- colours, landmarks, regions ---------------------------------------------------------------
def _skin_colours(shape: HeadShape, p: np.ndarray, alpha: np.ndarray, theta: np.ndarray):
    """(N, 3) colours of the skin and the masks used for regions."""
    c = shape.c
    rgb = np.tile(np.asarray(c.skin), (len(p), 1))
    x, y, z = p.T
    front = np.cos(theta)
    # lips: between the lips' outer outlines, tapering to the corners
    half = c.mouth_width / 2.0
    taper = np.clip(1.0 - (x / half) ** 2, 0.0, 1.0)
    ym = np.interp(x, shape.mouth_line()[:, 0], shape.mouth_line()[:, 1])
    bow = 1.0 - 0.25 * np.exp(-0.5 * (x / 3.0) ** 2)   # the cupid's bow dips in the middle
    up = 7.5 * c.upper_lip * taper ** 0.55 * bow
    low = 9.5 * c.lower_lip * taper ** 0.6
    upper_lip = (front > 0.6) & (y >= ym) & (y <= ym + up) & (np.abs(x) < half)
    lower_lip = (front > 0.6) & (y < ym) & (y >= ym - low) & (np.abs(x) < half)
    lips = upper_lip | lower_lip
    # colour fades over ~1 mm at the lips' outline (no jagged vertex-colour edge)
    inside = np.where(y >= ym, ym + up - y, y - (ym - low))
    lip_tint = smooth_between(-0.8, 0.8, inside) * (front > 0.6) * smooth_between(0.0, 0.08, taper)
    rgb = rgb * (1 - lip_tint[:, None]) + lip_tint[:, None] * np.asarray(c.lips)
    # blush on the cheeks
    for sx in (-1, 1):
        g = np.exp(-0.5 * (((x - sx * 38) / 14) ** 2 + ((y - (shape.y_nose + 4)) / 12) ** 2)) * (front > 0.3)
        rgb = rgb * (1 - 0.18 * g[:, None]) + 0.18 * g[:, None] * np.array([0.85, 0.45, 0.42])
    # eyebrows: an arc above each eye
    brows = {}
    for side, name in ((-1.0, "right_brow"), (1.0, "left_brow")):
        u = side * (x - side * shape.eye_x) / (0.62 * shape.eye_width)   # -1 inner .. 1 outer
        arc = shape.y_brow + 1.0 + 4.0 * (1 - u ** 2) - 2.0 * np.clip(u, 0, 1) ** 2
        thick = 3.2 * (1.0 - 0.35 * np.clip(u, 0, 1))
        mask = (np.abs(u) <= 1.0) & (np.abs(y - arc) <= thick) & (front > 0.3)
        brows[name] = mask
        tint = smooth_between(-0.6, 0.6, thick - np.abs(y - arc)) * smooth_between(1.0, 0.8, np.abs(u)) * (front > 0.3)
        rgb = rgb * (1 - 0.9 * tint[:, None]) + 0.9 * tint[:, None] * np.asarray(c.brow_color)
    # hair: above a hairline that is high at the front and low at the back
    hairline = np.radians(58.0 + 33.5 * (1 - front))
    hair_mask = (alpha < hairline) & (c.hair > 0)
    fade = smooth_between(0.0, np.radians(4.0), hairline - alpha) * c.hair
    rgb = rgb * (1 - fade[:, None]) + fade[:, None] * np.asarray(c.hair_color)
    return np.clip(rgb, 0, 1), {"lips": lips, "upper_lip": upper_lip, "lower_lip": lower_lip,
                                "hair": hair_mask & (fade > 0.5), **brows}


def generate_face(**conformation) -> Actor:
    """A new face from conformation parameters (see ``Conformation`` for names and ranges).

    Returns an Actor with skin and two eyeballs, vertex colours (skin, lips, brows, hair,
    sclera, iris, pupil), landmarks and named regions. Deterministic: the same parameters
    give the same mesh.
    """
    try:
        c = Conformation(**conformation)
    except TypeError as exc:  # an unknown keyword
        known = ", ".join(f.name for f in dataclasses.fields(Conformation))
        raise FaceError(f"generate_face: {exc}; conformation parameters are: {known}") from None
    shape = HeadShape(c)
    mesh = _triangulate_disk(shape, c.vertices)
    q, tris, lip_pairs = _split_mouth(shape, mesh)
    skin = shape.embed(q)
    alpha, theta = shape.disk_to_angles(q)
    tris = _outward(skin, tris, np.array([0.0, 0.0, 0.0]))
    colours, masks = _skin_colours(shape, skin, alpha, theta)
    parts_points, parts_faces, parts_colours = [skin], [tris], [colours]
    offset = len(skin)
    eyeballs = {}
    iris_angle, pupil_angle = np.radians(29.0), np.radians(12.0)
    for side, name in ((-1.0, "right_eyeball"), (1.0, "left_eyeball")):
        pts, fcs, polar = _eyeball(shape.eye_center(side), shape.eye_radius, iris_angle, pupil_angle)
        col = np.tile([0.94, 0.93, 0.90], (len(pts), 1))
        col[polar <= iris_angle + 1e-9] = c.iris
        col[polar <= pupil_angle + 1e-9] = (0.03, 0.03, 0.04)
        eyeballs[name] = np.arange(offset, offset + len(pts))
        parts_points.append(pts)
        parts_faces.append(_outward(pts, fcs, shape.eye_center(side)) + offset)
        parts_colours.append(col)
        offset += len(pts)
    mouth = {}
    for name, (pts, fcs, col) in _mouth_inside(shape).items():
        mouth[name] = np.arange(offset, offset + len(pts))
        parts_points.append(pts)
        parts_faces.append(fcs + offset)
        parts_colours.append(col)
        offset += len(pts)
    faces = np.vstack(parts_faces)
    points = _exactly_symmetric(np.vstack(parts_points), faces)
    colors = np.vstack(parts_colours)
    landmarks = _landmarks(shape, points, len(skin), eyeballs, lip_pairs)
    regions = _regions(shape, points, len(skin), masks, {**eyeballs, **mouth}, landmarks)
    actor = Actor(points, faces, colors, landmarks=landmarks, regions=regions, name=c.name)
    # fully rigged for animation: the rig's soft regions replace the hard colour regions of the
    # same names (lips, brows); the eyeballs are exact already
    rigged = auto_rig(actor.replace(regions={k: r for k, r in regions.items() if k not in _RIG_REPLACES}))
    # the teeth are rigid: the lower row turns wholly with the jaw, the upper row not at all
    # (the rig's jaw, a soft split along the lips' line, would bend both)
    jaw = rigged.regions["jaw"].dense()
    jaw[mouth["upper_teeth"]], jaw[mouth["lower_teeth"]] = 0.0, 1.0
    regions = {**rigged.regions, "jaw": Region.from_weights(jaw, dict(rigged.regions["jaw"].source))}
    return rigged.replace(regions=regions, basic_parameters={**rigged.basic_parameters, **c.animation_maxima()})


_RIG_REPLACES = ("upper_lip", "lower_lip", "right_brow", "left_brow")


def _exactly_symmetric(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Copy each right-side point onto its mirror partner, removing rounding differences."""
    partner = mirror_map(points, faces, tolerance=1e-3)
    right = np.flatnonzero((points[:, 0] < 0) & (partner >= 0))
    out = points.copy()
    out[partner[right]] = points[right] * np.array([-1.0, 1.0, 1.0])
    out[np.abs(points[:, 0]) < 1e-9, 0] = 0.0
    return out


def _nearest(points: np.ndarray, candidates: np.ndarray, target) -> int:
    d = ((points[candidates] - np.asarray(target, dtype=float)) ** 2).sum(axis=1)
    return int(candidates[np.argmin(d)])


def _landmarks(shape: HeadShape, points, n_skin, eyeballs, lip_pairs) -> dict:
    c = shape.c
    skin = np.arange(n_skin)
    front_skin = skin[points[:n_skin, 2] > 0]
    marks = {}

    def on_face(name, x, y):
        z = shape.depth_at(np.array([[x, y]]))[0]
        marks[name] = _nearest(points, front_skin, (x, y, z))

    for side, tag in ((-1.0, "right"), (1.0, "left")):
        outline = shape.eye_outline(side)
        inner, outer = outline[0], outline[len(outline) // 2]
        on_face(f"{tag}_eye_inner", *inner)
        on_face(f"{tag}_eye_outer", *outer)
        on_face(f"{tag}_upper_eyelid", *outline[len(outline) // 4])
        on_face(f"{tag}_lower_eyelid", *outline[3 * len(outline) // 4])
        ball = eyeballs[f"{tag}_eyeball"]
        marks[f"{tag}_pupil"] = int(ball[np.argmax(points[ball, 2])])
        for where, u in (("inner", -0.9), ("middle", 0.0), ("outer", 0.9)):
            x = side * shape.eye_x + side * u * 0.62 * shape.eye_width
            on_face(f"{tag}_brow_{where}", x, shape.y_brow + 1.0 + 4.0 * (1 - u * u))
        line = shape.mouth_line()
        corner = line[0] if side < 0 else line[-1]
        on_face(f"mouth_{tag}", *corner)
        hinge_y = -0.06 * c.head_height
        side_skin = skin[(np.sign(points[:n_skin, 0]) == side)]
        marks[f"jaw_{tag}"] = _nearest(points, side_skin, (side * 0.5 * c.head_width, hinge_y, 0.02 * c.head_depth))
        marks[f"ear_{tag}"] = _nearest(points, side_skin, (side * 0.6 * c.head_width, -0.04 * c.head_height, -8.0))
    midline = front_skin[np.abs(points[front_skin, 0]) < 1.5]
    nose_zone = midline[(points[midline, 1] < shape.y_nasion) & (points[midline, 1] > shape.y_nose)]
    marks["nose_tip"] = int(nose_zone[np.argmax(points[nose_zone, 2])])
    on_face("nasion", 0.0, shape.y_nasion)
    on_face("subnasale", 0.0, shape.y_nose)
    upper, lower = lip_pairs
    mid = np.argmin(np.abs(points[upper, 0]))
    marks["upper_lip"] = int(upper[mid])
    marks["lower_lip"] = int(lower[mid])
    chin_zone = midline[(points[midline, 1] < shape.y_mouth - 12) & (points[midline, 1] > shape.y_chin - 10)]
    marks["chin"] = int(chin_zone[np.argmax(points[chin_zone, 2])])
    marks["menton"] = _nearest(points, midline, (0.0, shape.y_chin, 0.6 * c.head_depth / 2))
    on_face("forehead", 0.0, 0.22 * c.head_height)
    marks["crown"] = int(skin[np.argmax(points[:n_skin, 1])])
    return marks


def _regions(shape: HeadShape, points, n_skin, masks, eyeballs, landmarks) -> dict:
    n = len(points)
    c = shape.c

    def padded(mask):
        full = np.zeros(n, dtype=bool)
        full[: len(mask)] = mask
        return full

    regions = {name: Region.from_mask(padded(mask), {"method": "region", "name": name})
               for name, mask in masks.items()}
    for name, idx in eyeballs.items():
        regions[name] = Region(idx, n, source={"method": "region", "name": name})
    skin = np.zeros(n, dtype=bool)
    skin[:n_skin] = True
    regions["skin"] = Region.from_mask(skin, {"method": "region", "name": "skin"})
    x, y, z = points.T
    front = skin & (z > 0)
    nose = front & (np.abs(x) < 0.55 * c.nose_width) & (y < shape.y_nasion + 4) & (y > shape.y_nose - 3)
    regions["nose"] = Region.from_mask(nose, {"method": "region", "name": "nose"})
    # the jaw and the cheeks are the rig's (auto_rig builds them from the landmarks)
    chin = front & (np.abs(x) < 22) & (y < shape.y_mouth - 12) & (y > shape.y_chin - 8)
    regions["chin"] = Region.from_mask(chin, {"method": "region", "name": "chin"})
    forehead = front & (y > shape.y_brow + 6) & (np.abs(x) < 50) & ~padded(masks["hair"])
    regions["forehead"] = Region.from_mask(forehead, {"method": "region", "name": "forehead"})
    return regions
