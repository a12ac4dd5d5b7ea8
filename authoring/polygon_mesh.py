"""Outlines to well-shaped triangle meshes: earcut, Steiner points on a hexagonal grid, Lawson flips.

Design notes
------------
* The boundary is resampled first (evenly by arc length, or piece by piece
  between the drawing's nodes so corners stay sharp), triangulated with
  ``mapbox_earcut`` (holes included), then refined: interior points on a
  hexagonal grid of the target edge length are inserted and the mesh is flipped
  to constrained Delaunay, then smoothed a few rounds (Laplacian, each undone
  if it would squash a triangle). The triangles come out close to equilateral:
  no angle under about 20 degrees away from sharp corners of the outline.
* Vertex order: every boundary loop in turn (the outline counter-clockwise,
  then each hole clockwise), then the interior points. `Mesh.loops` keeps the
  loops' vertex indices; `Mesh.loop_params` each boundary vertex's place on
  its loop, for matching other outlines to it.
* Deterministic: the same outline gives the same arrays, bit for bit.
"""
import math
from dataclasses import dataclass, field

import mapbox_earcut
import numpy as np

from toon25d.core import area_centroid, triangle_signed_areas

from .delaunay_refine import FlipTriangulation
from .outline_geometry import closed_arc_length, counter_clockwise, distance_to_loops, inside_loops, polygon_area, resample_closed


class MeshingError(ValueError):
    """An outline that cannot be meshed (too small for the edge length, or degenerate)."""


@dataclass
class Mesh:
    """A 2D triangle mesh.

    Attributes
    ----------
    vertices : (n, 2) float array
        The boundary loops' points first (in loop order), then interior points.
    triangles : (F, 3) int array
        Counter-clockwise.
    boundary : int
        How many of the first vertices are on a boundary loop.
    loops : list of int arrays
        Vertex indices of each boundary loop, in order (outline counter-clockwise, holes clockwise).
    loop_params : list of float arrays
        Per loop, each vertex's place on the drawn loop: ``k + t`` for the
        fraction t of the way from node k to node k+1 of the drawing (a loop
        without nodes has one node, so this is the arc-length fraction).
    """

    vertices: np.ndarray
    triangles: np.ndarray
    boundary: int
    loops: list = field(default_factory=list)
    loop_params: list = field(default_factory=list)

    def __post_init__(self):
        self.vertices = np.asarray(self.vertices, dtype=float)
        self.triangles = np.asarray(self.triangles, dtype=np.int64)
        self.boundary = int(self.boundary)
        if not self.loops:
            self.loops = [np.arange(self.boundary)]
            self.loop_params = [np.arange(self.boundary) / max(self.boundary, 1)]

    def moved(self, offset=(0.0, 0.0), scale=1.0):
        """A copy scaled about the origin, then translated."""
        return Mesh(self.vertices * scale + np.asarray(offset, dtype=float), self.triangles, self.boundary,
                    self.loops, self.loop_params)

    @property
    def centroid(self):
        """(2,) area-weighted centroid."""
        return area_centroid(self.vertices, self.triangles)


def signed_areas(vertices, triangles):
    """Signed triangle areas, positive for counter-clockwise (``(F,)`` array)."""
    return triangle_signed_areas(vertices, triangles)


def polygon_mesh(outline, triangles=200, smoothing=4):
    """A well-shaped mesh of a simple closed outline, sized by a triangle count.

    Parameters
    ----------
    outline : (m, 2) array
        Dense simple polygon (either direction).
    triangles : int
        Roughly how many triangles to make.
    smoothing : int
        Laplacian smoothing rounds for the interior points.

    Returns
    -------
    mesh : Mesh
    """
    outline = counter_clockwise(outline)
    area = polygon_area(outline)
    perimeter = float(np.linalg.norm(np.diff(np.vstack([outline, outline[:1]]), axis=0), axis=1).sum())
    # F ~ 2 * interior + boundary points; interior ~ area / (0.866 h^2): solve for the spacing h.
    a, b, c = triangles, -perimeter, -2 * area / 0.866
    spacing = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    mesh = None
    for _ in range(3):
        boundary = resample_closed(outline, max(8, int(round(perimeter / spacing))))
        mesh = _mesh_loops([boundary], spacing, smoothing)
        got = len(mesh.triangles)
        if abs(got - triangles) <= 0.08 * triangles:
            break
        spacing *= math.sqrt(got / triangles)
    return mesh


def outline_mesh(loops, edge_length, nodes=None, smoothing=4):
    """A well-shaped mesh of an outline with holes, sized by a target edge length.

    Parameters
    ----------
    loops : list of (m_k, 2) arrays
        The outline first, then its holes (any direction each): dense closed
        polylines that do not cross.
    edge_length : float
        Target edge length (model units).
    nodes : list of (m_k,) bool arrays, optional
        Points of each loop that must become vertices (the drawing's nodes:
        corners stay sharp). Default: each loop's first point only.
    smoothing : int

    Returns
    -------
    mesh : Mesh
        With `loops` and `loop_params` set (parameters count nodes).

    Raises
    ------
    MeshingError
    """
    if not (edge_length > 0 and math.isfinite(edge_length)):
        raise MeshingError(f"outline_mesh: edge length must be a positive number, got {edge_length}")
    resampled, params = [], []
    for k, loop in enumerate(loops):
        loop = np.asarray(loop, dtype=float)
        marks = np.zeros(len(loop), dtype=bool) if nodes is None else np.asarray(nodes[k], dtype=bool).copy()
        marks[0] = True
        # The outline runs counter-clockwise and holes clockwise (earcut's and the mesh's convention).
        want_ccw = k == 0
        if (polygon_area(loop) > 0) != want_ccw:
            # Reverse, keeping the first point first so node numbering still starts there.
            loop = np.vstack([loop[:1], loop[:0:-1]])
            marks = np.concatenate([marks[:1], marks[:0:-1]])
        points, param = _resample_between_nodes(loop, marks, edge_length)
        resampled.append(points)
        params.append(param)
    mesh = _mesh_loops(resampled, edge_length, smoothing)
    mesh.loop_params = params
    return mesh


def _resample_between_nodes(loop, marks, spacing):
    """Boundary points: every node, and points evenly spaced between neighbouring nodes.

    Returns
    -------
    points : (b, 2) array
    params : (b,) array
        Node index plus the fraction of the way to the next node.
    """
    cum, total = closed_arc_length(loop)
    node_idx = np.flatnonzero(marks)
    node_s = np.append(cum[node_idx], total)
    closed = np.vstack([loop, loop[:1]])
    cum_closed = np.append(cum, total)
    pieces = np.diff(node_s)
    counts = np.maximum(1, np.round(pieces / spacing).astype(int))
    # A loop needs at least 3 points (a hole or a tiny part seen at a coarse edge length).
    while counts.sum() < max(3, min(8, int(round(total / spacing)))):
        counts[np.argmax(pieces / counts)] += 1
    s, param = [], []
    for k, (s0, length, n) in enumerate(zip(node_s[:-1], pieces, counts)):
        t = np.arange(n) / n
        s.append(s0 + t * length)
        param.append(k + t)
    s = np.concatenate(s)
    points = np.stack([np.interp(s, cum_closed, closed[:, 0]), np.interp(s, cum_closed, closed[:, 1])], axis=1)
    return points, np.concatenate(param)


def _mesh_loops(boundaries, spacing, smoothing):
    """Mesh resampled boundary loops (outline counter-clockwise first, holes clockwise)."""
    interior = _hex_grid(boundaries, spacing)
    boundary = np.vstack(boundaries)
    points = np.vstack([boundary, interior])
    ends = np.cumsum([len(b) for b in boundaries]).astype(np.uint32)
    first = mapbox_earcut.triangulate_float64(boundary, ends).reshape(-1, 3).astype(np.int64)
    if len(first) == 0:
        raise MeshingError("outline_mesh: the outline has no area to triangulate (too thin, or crossing itself)")
    # earcut's winding follows the input; make sure they are counter-clockwise.
    if signed_areas(boundary, first).sum() < 0:
        first = first[:, ::-1]
    tri = FlipTriangulation(points, first)
    nb = len(boundary)
    # With holes, earcut leaves out outline points on straight runs: put each back on its edge.
    missing = np.setdiff1d(np.arange(nb), first.ravel())
    for k in missing:
        tri.insert_on_boundary(int(k))
    tri.flip_degenerate()
    used = np.zeros(len(points), dtype=bool)
    used[:nb] = True
    for k in range(nb, len(points)):
        used[k] = tri.insert(k)
    tri.flip_to_delaunay()
    faces = tri.array()
    points, faces = _drop_unused(points, faces, used)
    for _ in range(smoothing):
        points = _smooth_interior(points, faces, nb)
        tri = FlipTriangulation(points, faces)
        tri.flip_to_delaunay()
        faces = tri.array()
    areas = signed_areas(points, faces)
    if not np.all(areas > 1e-6 * spacing * spacing):
        raise MeshingError(f"outline_mesh: a degenerate triangle survived (area {areas.min():.3g}); "
                           "a smaller edge length may help")
    used_vertices = np.zeros(len(points), dtype=bool)
    used_vertices[faces.ravel()] = True
    if not used_vertices[:nb].all():
        raise MeshingError("outline_mesh: the outline touches or crosses itself (a boundary point is in no triangle)")
    starts = np.concatenate([[0], np.cumsum([len(b) for b in boundaries])])
    loops = [np.arange(starts[k], starts[k + 1]) for k in range(len(boundaries))]
    params = [np.arange(len(b)) / len(b) for b in boundaries]
    return Mesh(points, faces, nb, loops, params)


def _drop_unused(points, faces, used):
    remap = np.cumsum(used) - 1
    return points[used], remap[faces]


def _smooth_interior(points, faces, n_boundary):
    """One Laplacian step for interior points; kept only if no triangle degenerates."""
    n = len(points)
    total = np.zeros_like(points)
    count = np.zeros(n)
    for i, j in ((0, 1), (1, 2), (2, 0), (1, 0), (2, 1), (0, 2)):
        np.add.at(total, faces[:, i], points[faces[:, j]])
        np.add.at(count, faces[:, i], 1.0)
    moved = points.copy()
    moved[n_boundary:] = total[n_boundary:] / np.maximum(count[n_boundary:, None], 1.0)
    before = signed_areas(points, faces)
    after = signed_areas(moved, faces)
    if np.all(after > 0.25 * before):
        return moved
    return points


def _hex_grid(boundaries, spacing):
    """Interior Steiner points on a hexagonal grid, inside the outline, away from every loop.

    Returns
    -------
    points : (q, 2) array
        Row by row, bottom to top, left to right.
    """
    outline = boundaries[0]
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    center = 0.5 * (lo + hi)
    dy = spacing * math.sqrt(3) / 2
    rows = int(math.ceil((hi[1] - lo[1]) / dy / 2)) + 1
    cols = int(math.ceil((hi[0] - lo[0]) / spacing / 2)) + 1
    r = np.arange(-rows, rows + 1)
    c = np.arange(-cols, cols + 1)
    shift = np.where(r % 2 == 1, 0.5 * spacing, 0.0)
    xs = center[0] + c[None, :] * spacing + shift[:, None]
    ys = np.broadcast_to(center[1] + r[:, None] * dy, xs.shape)
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    pts = pts[inside_loops(pts, boundaries)]
    if len(pts):
        pts = pts[distance_to_loops(pts, boundaries) > 0.55 * spacing]
    return pts
