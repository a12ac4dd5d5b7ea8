"""Mesh building and smooth warps for the sample characters.

A part's base mesh is built once: an outline polygon (a closed spline, an
ellipse, a tube around a curve), meshed by `toon25d.authoring.polygon_mesh`
(the mesher artists' drawings go through too).
Every key view's shape is then made from that same mesh by smooth warps, so
all views share one vertex order and one triangulation.

Everything here is deterministic arithmetic: the same call gives the same
arrays, bit for bit, every run.
"""
import math

import numpy as np
from scipy.interpolate import CubicSpline

# Meshing is the authoring package's (artists' drawings use the same mesher).
from toon25d.authoring.outline_geometry import counter_clockwise, polygon_area, resample_closed  # noqa: F401
from toon25d.authoring.polygon_mesh import Mesh, polygon_mesh, signed_areas  # noqa: F401
from toon25d.core import area_centroid  # noqa: F401


# ---------------------------------------------------------------------------
# Outlines: closed polygons, counter-clockwise, no repeated last point.
# ---------------------------------------------------------------------------

def spline_outline(control_points, count=400):
    """A smooth closed curve through control points (periodic cubic spline).

    Parameters
    ----------
    control_points : (k, 2) array-like
        At least 3 points, in order around the shape (either direction).
    count : int
        Points of the dense result.

    Returns
    -------
    outline : (count, 2) array
        Counter-clockwise, evenly spaced by arc length.
    """
    p = np.asarray(control_points, dtype=float)
    closed = np.vstack([p, p[:1]])
    chord = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    t = np.concatenate([[0.0], np.cumsum(np.sqrt(chord))])  # centripetal
    spline = CubicSpline(t, closed, bc_type="periodic")
    dense = spline(np.linspace(0.0, t[-1], 8 * count, endpoint=False))
    return resample_closed(counter_clockwise(dense), count)


def ellipse_outline(rx, ry, count=400, center=(0.0, 0.0), start_angle=-90.0):
    """An axis-aligned ellipse.

    Parameters
    ----------
    rx, ry : float
        Semi-axes.
    count : int
    center : (2,) array-like
    start_angle : float
        Degrees; where the first point lies (default: the bottom).

    Returns
    -------
    outline : (count, 2) array
        Counter-clockwise.
    """
    a = np.radians(start_angle) + np.linspace(0.0, 2 * np.pi, 8 * count, endpoint=False)
    dense = np.stack([center[0] + rx * np.cos(a), center[1] + ry * np.sin(a)], axis=1)
    return resample_closed(dense, count)


def superellipse_outline(rx, ry, exponent, count=400, center=(0.0, 0.0)):
    """A superellipse |x/rx|^e + |y/ry|^e = 1 (e > 2 is boxier than an ellipse).

    Returns
    -------
    outline : (count, 2) array
        Counter-clockwise, starting at the bottom.
    """
    a = -np.pi / 2 + np.linspace(0.0, 2 * np.pi, 8 * count, endpoint=False)
    c, s = np.cos(a), np.sin(a)
    x = rx * np.sign(c) * np.abs(c) ** (2.0 / exponent)
    y = ry * np.sign(s) * np.abs(s) ** (2.0 / exponent)
    dense = np.stack([center[0] + x, center[1] + y], axis=1)
    return resample_closed(dense, count)


def smooth_path(control_points, count=400):
    """A smooth open curve through control points (natural cubic spline, centripetal).

    Parameters
    ----------
    control_points : (k, d) array-like
        At least 2 points, in 2D or 3D.
    count : int

    Returns
    -------
    curve : (count, d) array
        Sampled at evenly spaced spline parameters from the first point to the last.
    """
    p = np.asarray(control_points, dtype=float)
    if len(p) == 2:
        u = np.linspace(0.0, 1.0, count)[:, None]
        return p[0] + u * (p[1] - p[0])
    chord = np.linalg.norm(np.diff(p, axis=0), axis=1)
    t = np.concatenate([[0.0], np.cumsum(np.sqrt(chord))])
    spline = CubicSpline(t / t[-1], p, bc_type="natural")
    return spline(np.linspace(0.0, 1.0, count))


def curve_frames(curve):
    """Unit tangents and left normals of a dense 2D polyline.

    Parameters
    ----------
    curve : (m, 2) array

    Returns
    -------
    tangent, normal : (m, 2) arrays
        ``normal`` is the tangent turned 90 degrees counter-clockwise.
    """
    tangent = np.gradient(curve, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    return tangent, normal


def tube_outline_dense(curve, radius, count=400):
    """The outline of a rounded tube around a dense 2D curve.

    Parameters
    ----------
    curve : (m, 2) array
        Dense centerline.
    radius : (m,) array
        Half width at each curve point; the ends get round caps.
    count : int

    Returns
    -------
    outline : (count, 2) array
        Counter-clockwise. The curve must bend gently next to its width
        (curvature radius over the local half width), or the sides cross.
    """
    tangent, normal = curve_frames(curve)
    left = curve + radius[:, None] * normal
    right = curve - radius[:, None] * normal
    angles = np.linspace(0.0, np.pi, 64)[1:-1]

    def cap(center, direction, rad):
        # From the right side (-normal) round the tip to the left side (+normal).
        n = np.array([-direction[1], direction[0]])
        return center + rad * (-np.cos(angles)[:, None] * n + np.sin(angles)[:, None] * direction)

    end_cap = cap(curve[-1], tangent[-1], radius[-1])
    start_cap = cap(curve[0], -tangent[0], radius[0])
    dense = np.vstack([right, end_cap, left[::-1], start_cap])
    return resample_closed(counter_clockwise(dense), count)


class Tube:
    """A limb or tail: a round tube along a 3D curve, drawable from any view.

    The base mesh is the tube around the curve's front projection (x, y).
    Every vertex keeps tube coordinates (u, along, across): the curve
    parameter of its nearest centerline point, and its offsets along the
    tangent and the normal there. In another view the same coordinates are
    laid on that view's projection of the curve: a smooth map that keeps the
    tube's width and round caps, and flips nothing as long as the projected
    curve bends more gently than the tube is wide and does not stop short.

    Parameters
    ----------
    path : (k, 3) array-like
        Control points of the centerline, model space.
    radii : (k,) array-like
        Half widths at the control points.
    triangles : int
        Roughly how many triangles the mesh gets.
    """

    SAMPLES = 600
    # Seen nearly end-on, a tube's projected centerline would shrink to a
    # point and crush its triangles; it is kept at least this fraction of the
    # curve's 3D length (see `shape`).
    MIN_LENGTH = 0.4

    def __init__(self, path, radii, triangles=150):
        self.path = np.asarray(path, dtype=float)
        self.curve = smooth_path(self.path, self.SAMPLES)  # (m, 3)
        k = len(self.path)
        u = np.linspace(0.0, 1.0, self.SAMPLES)
        self.radius = np.interp(u, np.linspace(0.0, 1.0, k), np.asarray(radii, dtype=float))
        front = self.curve[:, :2]
        self.mesh = polygon_mesh(tube_outline_dense(front, self.radius), triangles)
        self.coords = tube_coordinates(self.mesh.vertices, front)

    def shape(self, R, motion=None):
        """The tube's vertices seen through a view rotation.

        Parameters
        ----------
        R : (3, 3) array
            Model to camera.
        motion : callable, optional
            ``(m, 3) -> (m, 3)`` moving the centerline first (a pose).

        Returns
        -------
        vertices : (n, 2) array
            Model units, placed (not relative to an anchor).
        """
        curve = self.curve if motion is None else motion(self.curve)
        seen = (curve @ R.T)[:, :2]
        need = self.MIN_LENGTH * _length(curve)
        got = _length(seen)
        if got < need:
            # Nearly end-on: straighten the short projected curve toward its
            # chord (a short curve bends too tightly for the tube's width),
            # then lengthen it along the front drawing's chord, turned with
            # the view's roll, up to the minimum length.
            u = _arc_fraction(curve)[:, None]
            straightness = min(1.0, 2.0 * (1.0 - got / need))
            line = seen[0] + u * (seen[-1] - seen[0])
            seen = (1.0 - straightness) * seen + straightness * line
            roll = math.atan2(R[1, 0] - R[0, 1], R[0, 0] + R[1, 1])
            c, s = math.cos(roll), math.sin(roll)
            chord = np.array([[c, -s], [s, c]]) @ (curve[-1, :2] - curve[0, :2])
            chord /= max(float(np.linalg.norm(chord)), 1e-9)
            seen = seen + u * chord * max(0.0, need - _length(seen))
        return lay_on_curve(self.coords, seen)


def _length(curve):
    """Length of a polyline (m, d)."""
    return float(np.linalg.norm(np.diff(curve, axis=0), axis=1).sum())


def _arc_fraction(curve):
    """(m,) arc length from the start of a polyline, as a fraction of its length."""
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    return s / max(s[-1], 1e-12)


def tube_coordinates(points, curve):
    """Tube coordinates of points around a dense 2D curve.

    Parameters
    ----------
    points : (n, 2) array
    curve : (m, 2) array

    Returns
    -------
    coords : (n, 3) array
        (index of the nearest curve point, offset along its tangent, offset
        along its normal).
    """
    tangent, normal = curve_frames(curve)
    d2 = ((points[:, None, :] - curve[None]) ** 2).sum(-1)
    nearest = np.argmin(d2, axis=1)
    rel = points - curve[nearest]
    along = (rel * tangent[nearest]).sum(1)
    across = (rel * normal[nearest]).sum(1)
    return np.stack([nearest.astype(float), along, across], axis=1)


def lay_on_curve(coords, curve):
    """Points with tube coordinates `coords`, laid on another dense curve of the same sampling.

    Parameters
    ----------
    coords : (n, 3) array
        From `tube_coordinates`.
    curve : (m, 2) array

    Returns
    -------
    points : (n, 2) array
    """
    tangent, normal = curve_frames(curve)
    k = coords[:, 0].astype(int)
    return curve[k] + coords[:, 1:2] * tangent[k] + coords[:, 2:3] * normal[k]


def rounded_polygon(corners, radius, count=400):
    """A polygon with circular-arc rounded corners.

    Parameters
    ----------
    corners : (k, 2) array-like
        Corner points, in order.
    radius : float or (k,) array-like
        Rounding radius per corner (clipped to fit the sides).
    count : int

    Returns
    -------
    outline : (count, 2) array
        Counter-clockwise.
    """
    p = counter_clockwise(np.asarray(corners, dtype=float))
    k = len(p)
    rad = np.broadcast_to(np.asarray(radius, dtype=float), (k,))
    dense = []
    for i in range(k):
        prev, here, nxt = p[i - 1], p[i], p[(i + 1) % k]
        a = prev - here
        b = nxt - here
        la, lb = np.linalg.norm(a), np.linalg.norm(b)
        a, b = a / la, b / lb
        half = math.acos(float(np.clip(a @ b, -1.0, 1.0))) / 2
        dist = min(rad[i] / math.tan(half), 0.45 * la, 0.45 * lb)
        r = dist * math.tan(half)
        start = here + a * dist
        end = here + b * dist
        bis = (a + b) / np.linalg.norm(a + b)
        center = here + bis * (r / math.sin(half))
        a0 = math.atan2(*(start - center)[::-1])
        a1 = math.atan2(*(end - center)[::-1])
        turn = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
        for u in np.linspace(0.0, 1.0, 24):
            ang = a0 + u * turn
            dense.append(center + r * np.array([math.cos(ang), math.sin(ang)]))
    return resample_closed(counter_clockwise(np.array(dense)), count)


def mirror_x(points):
    """Points mirrored left-right (x -> -x), order reversed to stay counter-clockwise.

    Parameters
    ----------
    points : (m, 2) array

    Returns
    -------
    points : (m, 2) array
    """
    out = np.asarray(points, dtype=float) * np.array([-1.0, 1.0])
    return out[::-1].copy()


# ---------------------------------------------------------------------------
# Smooth warps: (n, 2) points -> (n, 2) points, orientation preserving when
# used within the limits each states.
# ---------------------------------------------------------------------------

def smoothstep(edge0, edge1, x):
    """0 below edge0, 1 above edge1, a C1 cubic in between (edges may be in either order)."""
    t = np.clip((np.asarray(x, dtype=float) - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def rotation_2d(degrees):
    """(2, 2) counter-clockwise rotation matrix."""
    a = math.radians(degrees)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def rotate(points, degrees, pivot=(0.0, 0.0)):
    """Points rotated counter-clockwise about a pivot.

    Parameters
    ----------
    points : (n, 2) array
    degrees : float
    pivot : (2,) array-like

    Returns
    -------
    points : (n, 2) array
    """
    pivot = np.asarray(pivot, dtype=float)
    return pivot + (points - pivot) @ rotation_2d(degrees).T


def shear_below(points, y_start, y_end, dx):
    """Shift x by ``dx * smoothstep`` from ``y_start`` (no shift) to ``y_end`` (full shift).

    A pure shear in x as a function of y: the Jacobian has determinant 1, so it
    can never flip a triangle.

    Returns
    -------
    points : (n, 2) array
    """
    out = points.copy()
    out[:, 0] += dx * smoothstep(y_start, y_end, points[:, 1])
    return out


def stretch_y_below(points, y_start, y_end, factor):
    """Scale y distances below ``y_start`` progressively (a smooth squash or stretch).

    Maps y to ``y_start + integral of (1 + (factor - 1) * s(y))``, with s the
    smoothstep from y_start to y_end; the derivative stays between 1 and
    `factor`, so for factor > 0 nothing flips.

    Returns
    -------
    points : (n, 2) array
    """
    out = points.copy()
    y = points[:, 1]
    grid = np.linspace(min(y.min(), y_end), y_start, 512)
    rate = 1.0 + (factor - 1.0) * smoothstep(y_start, y_end, grid)
    # cumulative integral from y_start downwards
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(grid))])
    cum = cum - cum[-1]
    below = y < y_start
    out[below, 1] = y_start + np.interp(y[below], grid, cum)
    return out


def flare_below(points, y_start, y_end, factor, x_center=0.0):
    """Scale x about `x_center` by 1 -> `factor` going from y_start to y_end.

    Jacobian determinant ``1 + (factor - 1) * s(y)``: positive for factor > 0.

    Returns
    -------
    points : (n, 2) array
    """
    out = points.copy()
    s = smoothstep(y_start, y_end, points[:, 1])
    out[:, 0] = x_center + (points[:, 0] - x_center) * (1.0 + (factor - 1.0) * s)
    return out


def radial_morph(points, center, target_radius, outline, amount=1.0):
    """Morph a star-shaped part's outline toward another star-shaped outline.

    Each point is scaled about `center` by ``(target_radius(theta) / r_outline(theta)) ** amount``,
    with ``r_outline`` where the ray from `center` at that angle leaves the
    part's own outline. A radial scale by a smooth positive function of the
    angle has Jacobian determinant ``scale^2 > 0``: it cannot flip a triangle.

    Parameters
    ----------
    points : (n, 2) array
    center : (2,) array-like
        Must see the whole outline (the part is star-shaped about it).
    target_radius : callable
        ``(k,) angles in radians -> (k,) radii``.
    outline : (m, 2) array
        The part's boundary polygon, in order (for a `Mesh`, its first
        ``boundary`` vertices, moved like `points`).
    amount : float
        0 keeps the shape, 1 reaches the target outline.

    Returns
    -------
    points : (n, 2) array
    """
    center = np.asarray(center, dtype=float)
    rel = points - center
    theta = np.arctan2(rel[:, 1], rel[:, 0])
    own = _ray_exit_radius(np.asarray(outline, dtype=float) - center, theta)
    scale = (np.asarray(target_radius(theta), dtype=float) / own) ** amount
    return center + rel * scale[:, None]


def _ray_exit_radius(outline, theta):
    """Distance from the origin along each angle to a closed polygon around it.

    Parameters
    ----------
    outline : (m, 2) array
        Star-shaped about the origin.
    theta : (k,) array

    Returns
    -------
    radius : (k,) array
        The farthest crossing (the polygon's boundary in that direction).
    """
    a = outline
    b = np.roll(outline, -1, axis=0)
    d = np.stack([np.cos(theta), np.sin(theta)], axis=1)  # (k, 2)
    e = b - a  # (m, 2)
    # Solve t * d = a + s * e for t (along the ray) and s in [0, 1] (along the edge).
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a[None, :, 0] * e[None, :, 1] - a[None, :, 1] * e[None, :, 0]) / den
        s = (a[None, :, 0] * d[:, None, 1] - a[None, :, 1] * d[:, None, 0]) / den
    hit = (np.abs(den) > 1e-12) & (s >= -1e-9) & (s <= 1 + 1e-9) & (t > 0)
    return np.where(hit, t, 0.0).max(axis=1)


def ellipse_radius(rx, ry):
    """``theta -> radius`` of an axis-aligned ellipse, for `radial_morph`."""
    def radius(theta):
        return 1.0 / np.sqrt((np.cos(theta) / rx) ** 2 + (np.sin(theta) / ry) ** 2)
    return radius
