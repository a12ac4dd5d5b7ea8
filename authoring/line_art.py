"""Line art as meshes: an SVG stroke becomes a strip of triangles that morphs with its part.

Design notes
------------
* A stroke is drawn centred on its path, over the fill (SVG paints the fill,
  then the stroke). So a filled part's outline is a strip with one vertex on
  each side of every boundary vertex of the fill's mesh, half the stroke width
  away: the strip's vertices are *derived* from the fill's vertices in every
  view, so the strip has the same topology in every view and follows the fill
  wherever the fill goes (matched views, inferred views, mirrored views).
* An open stroked path (a mouth, a brow) is a *line part*: its centre line is
  resampled to the same number of samples in every view (node to node when the
  node counts agree, by arc length otherwise), then widened the same way, with
  its caps.
* Joins: on the outer side of a turn the offset is the miter point when the
  join is ``miter`` and the miter ratio is within ``stroke-miterlimit`` (SVG's
  rule), else half the width along the bisector (a bevel-like corner; a round
  join is drawn the same: one vertex per corner keeps the topology fixed). On
  the inner side it is the miter point, shortened where it would cross the
  neighbouring edges, so no triangle of the strip turns over in the base view.
* Everything here is pure numpy on (n, 2) arrays in model units (y up).
"""
import math
from collections.abc import Sequence
from typing import Optional, Union

import numpy as np

from toon25d.core import triangle_signed_areas

# A round cap is a half-disc of this many segments (the topology is fixed, so the
# count cannot follow the width; 8 segments differ from a true semicircle by 2% of
# the half-width, under a pixel at cartoon stroke widths).
ROUND_CAP_SEGMENTS = 8
# The inner offset of a corner reaches along its edges at most this fraction of the
# shorter one: past half an edge the offsets of neighbouring vertices would cross.
INNER_REACH = 0.45
# How many times the offsets of a strip's turned-over triangles are halved before
# giving up (each halving brings the strip halfway back to its centre line).
SHRINK_STEPS = 12
# Default spacing of a line part's samples, as a fraction of the drawing's height.
LINE_SPACING = 1.0 / 120.0
# A line part has at least this many samples, and at most this many (a limit on
# vertices: 2 per sample).
MIN_LINE_SAMPLES = 4
MAX_LINE_SAMPLES = 2048


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _offsets(points, closed, half_width, join, miter_limit):
    """Per point, the offset vectors to the strip's two sides.

    Parameters
    ----------
    points : (m, 2) array
    closed : bool
    half_width : float
    join : {"miter", "round", "bevel"}
    miter_limit : float

    Returns
    -------
    left, right : (m, 2) arrays
        Offsets to the left and to the right of the direction of travel.
    """
    m = len(points)
    if closed:
        prev_pt, next_pt = np.roll(points, 1, axis=0), np.roll(points, -1, axis=0)
    else:
        prev_pt = np.vstack([2 * points[:1] - points[1:2], points[:-1]])
        next_pt = np.vstack([points[1:], 2 * points[-1:] - points[-2:-1]])
    d_in = points - prev_pt
    d_out = next_pt - points
    len_in = np.linalg.norm(d_in, axis=1)
    len_out = np.linalg.norm(d_out, axis=1)
    t_in, t_out = _unit(d_in), _unit(d_out)
    # Left normals of the two edges meeting at each point.
    n_in = np.stack([-t_in[:, 1], t_in[:, 0]], axis=1)
    n_out = np.stack([-t_out[:, 1], t_out[:, 0]], axis=1)
    bis = n_in + n_out
    straight_back = np.linalg.norm(bis, axis=1) < 1e-9
    bis = np.where(straight_back[:, None], n_out, bis)
    bis = _unit(bis)
    cos_half = np.clip(np.einsum("ij,ij->i", bis, n_out), 1e-6, 1.0)
    miter = half_width / cos_half  # distance to the miter point along the bisector
    turn = _cross(t_in, t_out)  # > 0: turning left, so the right side is the outer one
    # Inner side: the miter point, kept short of the neighbouring edges.
    shorter = np.minimum(len_in, len_out)
    if not closed:
        shorter[0], shorter[-1] = len_out[0], len_in[-1]
    # The miter point lies `miter * sin_half` along each edge from the corner: keep that short of the edges.
    sin_half = np.sqrt(np.clip(1.0 - cos_half ** 2, 0.0, 1.0))
    reach = INNER_REACH * shorter / np.maximum(sin_half, 1e-12)
    inner = np.minimum(miter, np.maximum(reach, half_width * 0.25))
    # Outer side: SVG's miter rule (the miter ratio, miter length over stroke width,
    # is 1/cos_half), else half the width.
    if join == "miter":
        outer = np.where(1.0 / cos_half <= miter_limit, miter, half_width)
    else:
        outer = np.full(m, float(half_width))
    left_len = np.where(turn > 0, inner, outer)
    right_len = np.where(turn > 0, outer, inner)
    flat = np.abs(turn) < 1e-12
    left_len = np.where(flat, half_width, left_len)
    right_len = np.where(flat, half_width, right_len)
    return bis * left_len[:, None], -bis * right_len[:, None]


def _flags(closed, count):
    """`closed` for each of `count` polylines (one flag for all, or one each)."""
    return [bool(closed)] * count if isinstance(closed, (bool, np.bool_)) else [bool(c) for c in closed]


def cap_vertex_count(cap: str) -> int:
    """How many vertices one cap of an open line adds (the strip's layout)."""
    return {"round": ROUND_CAP_SEGMENTS - 1, "square": 2}.get(cap, 0)


def _caps(pts, half, cap, side=1.0):
    """The two caps' extra points: start (left side round the back to the right), end (right round to left);
    `side` -1 swaps left and right (`line_vertices`)."""
    t0, t1 = _unit(pts[1] - pts[0]), _unit(pts[-1] - pts[-2])
    n0, n1 = side * np.array([-t0[1], t0[0]]), side * np.array([-t1[1], t1[0]])
    if cap == "round":
        a = np.linspace(0.0, math.pi, ROUND_CAP_SEGMENTS + 1)[1:-1]
        c, s = np.cos(a)[:, None], np.sin(a)[:, None]
        return pts[0] + half * (c * n0 - s * t0), pts[-1] + half * (-c * n1 + s * t1)
    if cap == "square":
        return (pts[0] + half * np.array([n0 - t0, -n0 - t0]),
                pts[-1] + half * np.array([t1 - n1, t1 + n1]))
    return np.zeros((0, 2)), np.zeros((0, 2))


def line_triangles(sizes: Sequence[int], closed: Union[bool, Sequence[bool]], cap: str = "butt") -> np.ndarray:
    """The triangles of strips along polylines: the same in every view.

    Vertex layout, per polyline of m points: its m left-side vertices, its m
    right-side vertices, then (open polylines with caps) the start cap's
    vertices and the end cap's.

    Parameters
    ----------
    sizes : list of int
        Points per polyline.
    closed : bool or list of bool
        For all polylines, or for each.
    cap : {"butt", "round", "square"}
        Open polylines only.

    Returns
    -------
    triangles : (F, 3) int array
        Not yet oriented (see `line_mesh`).
    """
    tris, base = [], 0
    for m, shut in zip(sizes, _flags(closed, len(sizes))):
        k = 0 if shut else cap_vertex_count(cap)
        left = base + np.arange(m)
        right = base + m + np.arange(m)
        cur = np.arange(m) if shut else np.arange(m - 1)
        nxt = (cur + 1) % m
        tris.append(np.stack([right[cur], right[nxt], left[nxt]], axis=1))
        tris.append(np.stack([right[cur], left[nxt], left[cur]], axis=1))
        base += 2 * m
        if k:
            # Each cap is convex: a fan from one of its side vertices covers it.
            for ring in (np.concatenate([[left[0]], base + np.arange(k), [right[0]]]),
                         np.concatenate([[right[-1]], base + k + np.arange(k), [left[-1]]])):
                tris.append(np.stack([np.full(len(ring) - 2, ring[0]), ring[1:-1], ring[2:]], axis=1))
            base += 2 * k
    return np.vstack(tris).astype(np.int64) if tris else np.zeros((0, 3), dtype=np.int64)


def line_vertices(polylines: Sequence[np.ndarray], closed: Union[bool, Sequence[bool]], width: float, join: str = "miter",
                  cap: str = "butt", miter_limit: float = 4.0, scale: Optional[Sequence[np.ndarray]] = None,
                  side: float = 1.0) -> np.ndarray:
    """A strip's vertices in one view (the layout of `line_triangles`).

    Parameters
    ----------
    polylines : list of (m_i, 2) arrays
        Centre lines, model units.
    closed : bool or list of bool
    width : float
        The stroke width, model units.
    join : {"miter", "round", "bevel"}
    cap : {"butt", "round", "square"}
    miter_limit : float
    scale : list of (m_i,) arrays, optional
        Per point, a factor on its two offsets (`line_mesh` shrinks them
        where the base view's strip would turn over).
    side : {1.0, -1.0}
        -1 puts the left-side vertices on the right and the right-side ones
        on the left: a strip round a loop drawn turned over (running the
        other way round) stays on the same side of it as in the base view,
        so the strip is turned over with it (every triangle clockwise).

    Returns
    -------
    vertices : (n, 2) array
    """
    out = []
    half = 0.5 * float(width)
    for i, (pts, shut) in enumerate(zip(polylines, _flags(closed, len(polylines)))):
        pts = np.asarray(pts, dtype=float)
        left, right = _offsets(pts, shut, half, join, float(miter_limit))
        if scale is not None:
            left, right = left * scale[i][:, None], right * scale[i][:, None]
        if side < 0:
            left, right = right, left
        out += [pts + left, pts + right]
        if not shut and cap_vertex_count(cap):
            out += list(_caps(pts, half, cap, side))
    return np.vstack(out) if out else np.zeros((0, 2))


def line_mesh(polylines: Sequence[np.ndarray], closed: Union[bool, Sequence[bool]], width: float, join: str = "miter",
              cap: str = "butt", miter_limit: float = 4.0) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The strip of the base view: vertices, counter-clockwise triangles, and the offset factors.

    Where a triangle would be clockwise or degenerate (a tight turn folds the
    strip over itself), the offsets of its centre-line points are halved, up to
    `SHRINK_STEPS` times; the factors are kept for the other views.

    Returns
    -------
    vertices : (n, 2) array
    triangles : (F, 3) int array
    scale : list of (m_i,) arrays
    """
    sizes = [len(p) for p in polylines]
    triangles = line_triangles(sizes, closed, cap)
    vertices = line_vertices(polylines, closed, width, join, cap, miter_limit)
    if triangle_signed_areas(vertices, triangles).sum() < 0:
        triangles = triangles[:, ::-1].copy()
    vertices, scale = _unfolded(polylines, closed, width, triangles, join, cap, miter_limit,
                                [np.ones(m) for m in sizes], 1.0)
    return vertices, triangles, scale


def _owners(sizes, closed, cap):
    """(n,) per strip vertex, the index (over all polylines) of its centre-line point; -1 for caps."""
    out, base = [], 0
    for m, shut in zip(sizes, _flags(closed, len(sizes))):
        k = 0 if shut else cap_vertex_count(cap)
        idx = base + np.arange(m)
        out += [idx, idx]
        if k:
            out.append(np.full(2 * k, -1))
        base += m
    return np.concatenate(out) if out else np.zeros(0, dtype=np.int64)


def _arc_lengths(points, closed):
    pts = np.vstack([points, points[:1]]) if closed else points
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]), pts


def _at_lengths(points, closed, s):
    """Points at arc lengths `s` (k,) along a polyline."""
    cum, pts = _arc_lengths(points, closed)
    x = np.interp(s, cum, pts[:, 0])
    y = np.interp(s, cum, pts[:, 1])
    return np.stack([x, y], axis=1)


def _node_spans(nodes, closed, m):
    """Indices of the nodes and, per span between consecutive nodes, its (start, end) point indices."""
    idx = np.flatnonzero(nodes)
    if closed:
        ends = np.append(idx[1:], idx[0] + m)
    else:
        ends = idx[1:]
        idx = idx[:-1]
    return idx, ends


def line_plan(points: np.ndarray, nodes: np.ndarray, closed: bool, spacing: float) -> np.ndarray:
    """How many samples each span between two nodes gets, from the base view's drawing.

    Parameters
    ----------
    points : (m, 2) array
        The drawn centre line (dense, as flattened).
    nodes : (m,) bool array
        Which points are the path's nodes (the first is).
    closed : bool
    spacing : float
        Target distance between samples (model units).

    Returns
    -------
    plan : (S,) int array
        Samples per span; the line has ``plan.sum()`` samples, plus the end
        point when it is open.
    """
    m = len(points)
    cum, _ = _arc_lengths(points, closed)
    starts, ends = _node_spans(nodes, closed, m)
    lengths = cum[np.minimum(ends, len(cum) - 1)] - cum[starts]
    plan = np.maximum(1, np.round(lengths / spacing)).astype(np.int64)
    total = int(plan.sum()) + (0 if closed else 1)
    if total > MAX_LINE_SAMPLES:
        plan = np.maximum(1, np.floor(plan * (MAX_LINE_SAMPLES - 1) / total)).astype(np.int64)
    while int(plan.sum()) + (0 if closed else 1) < MIN_LINE_SAMPLES:
        plan[int(np.argmax(lengths / plan))] += 1
    return plan


def resample_line(points: np.ndarray, nodes: np.ndarray, closed: bool, plan: np.ndarray) -> np.ndarray:
    """The centre line's samples in one view.

    Node to node when this drawing has as many spans as `plan` (each span
    evenly by arc length), else evenly by arc length over the whole line.

    Returns
    -------
    samples : (M, 2) array
    """
    points = np.asarray(points, dtype=float)
    m = len(points)
    cum, _ = _arc_lengths(points, closed)
    starts, ends = _node_spans(nodes, closed, m)
    count = int(plan.sum()) + (0 if closed else 1)
    if len(starts) == len(plan):
        s = np.concatenate([cum[a] + (cum[min(b, len(cum) - 1)] - cum[a]) * np.arange(k) / k
                            for a, b, k in zip(starts, ends, plan)])
        if not closed:
            s = np.append(s, cum[-1])
    else:
        s = np.linspace(0.0, cum[-1], count, endpoint=not closed)
    return _at_lengths(points, closed, s)


def view_line_vertices(polylines: Sequence[np.ndarray], closed: Union[bool, Sequence[bool]], width: float,
                       triangles: np.ndarray, join: str = "miter", cap: str = "butt", miter_limit: float = 4.0,
                       scale: Optional[Sequence[np.ndarray]] = None, side: float = 1.0) -> np.ndarray:
    """`line_vertices` in a view other than the base, with no triangle turned over.

    A tight turn in this view can fold the strip where the base view's did
    not: there the offsets are halved (up to `SHRINK_STEPS` times), as
    `line_mesh` does in the base view.

    Parameters
    ----------
    triangles : (F, 3) int array
        The strip's triangles (counter-clockwise in the base view).
    side : {1.0, -1.0}
        -1 where the whole part is drawn turned over in this view: the strip
        is turned over with it (`line_vertices`), every triangle clockwise.
    Other parameters as `line_vertices`.

    Returns
    -------
    vertices : (n, 2) array
    """
    sizes = [len(p) for p in polylines]
    scale = [np.ones(m) for m in sizes] if scale is None else [np.asarray(k, dtype=float).copy() for k in scale]
    return _unfolded(polylines, closed, width, triangles, join, cap, miter_limit, scale, side)[0]


def _unfolded(polylines, closed, width, triangles, join, cap, miter_limit, scale, side):
    """`line_vertices` with the offsets of every folded triangle's points halved until none is.

    A triangle is folded where `side` times its signed area is at most 1e-8 of the strip's box
    diagonal squared; up to `SHRINK_STEPS` halvings.

    Returns
    -------
    vertices : (n, 2) array
    scale : list of (m_i,) arrays
        The offset factors used.
    """
    sizes = [len(p) for p in polylines]
    vertices = line_vertices(polylines, closed, width, join, cap, miter_limit, scale, side)
    extent = np.ptp(vertices, axis=0)
    floor = 1e-8 * float(extent @ extent)
    owner = _owners(sizes, closed, cap)
    for _ in range(SHRINK_STEPS):
        bad = side * triangle_signed_areas(vertices, triangles) <= floor
        if not bad.any():
            break
        points = np.unique(owner[triangles[bad]].ravel())
        points = points[points >= 0]
        if not len(points):
            break
        flat = np.concatenate(scale)
        flat[points] *= 0.5
        scale = np.split(flat, np.cumsum(sizes)[:-1])
        vertices = line_vertices(polylines, closed, width, join, cap, miter_limit, scale, side)
    return vertices, scale
