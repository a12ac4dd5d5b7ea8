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
* Bounded: `outline_mesh` estimates its vertex count from the loops' lengths
  and area (`estimate_mesh_vertices`) before it allocates anything, and
  refuses a mesh over `MAX_MESH_VERTICES`; the interior grid is laid only
  inside the outline, row by row, so an outline whose bounding box is far
  larger than its area (a sliver under a skew) costs what its mesh costs.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Optional

import mapbox_earcut
import numpy as np
from scipy.spatial import cKDTree

from toon25d.core import area_centroid, triangle_signed_areas

from .delaunay_refine import MAX_FLIP_TESTS, FlipTriangulation
from .outline_geometry import closed_arc_length, counter_clockwise, polygon_area, resample_closed

# The most vertices one mesh may have: 45 times the largest part of the samples (222 vertices);
# meshing grows faster than the count (this many take about 20 s on the project's 2-core machine when
# busy, half as many 7 s).
MAX_MESH_VERTICES = 10_000
# The hexagonal grid's cell: one interior point per h^2 sqrt(3)/2 of area.
HEX_CELL = math.sqrt(3) / 2
# Interior points closer than this many edge lengths to a loop are left out (they would make slivers).
LOOP_CLEARANCE = 0.55


class MeshingError(ValueError):
    """An outline that cannot be meshed (too small for the edge length, degenerate, or too big a mesh).

    Attributes
    ----------
    code : str
        ``"mesh.edge_length"`` for a mesh over `MAX_MESH_VERTICES` at the edge length asked for
        (``data["edge"]``: an edge length that fits), else "".
    data : dict
        The figures the message names (``data["hint"]``: its hint).
    """

    def __init__(self, message: str, code: str = "", **data: object) -> None:
        super().__init__(message)
        self.code = code
        self.data = data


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

    def moved(self, offset: Sequence[float] = (0.0, 0.0), scale: float = 1.0) -> "Mesh":
        """A copy scaled about the origin, then translated."""
        return Mesh(self.vertices * scale + np.asarray(offset, dtype=float), self.triangles, self.boundary,
                    self.loops, self.loop_params)

    @property
    def centroid(self) -> np.ndarray:
        """(2,) area-weighted centroid."""
        return area_centroid(self.vertices, self.triangles)


def signed_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Signed triangle areas, positive for counter-clockwise (``(F,)`` array)."""
    return triangle_signed_areas(vertices, triangles)


def polygon_mesh(outline: np.ndarray, triangles: int = 200, smoothing: int = 4) -> Mesh:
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

    Raises
    ------
    MeshingError
        A triangle count under 1 or over twice `MAX_MESH_VERTICES`.
    """
    if not 1 <= triangles <= 2 * MAX_MESH_VERTICES:
        raise MeshingError(f"polygon_mesh: the triangle count must be 1 to {2 * MAX_MESH_VERTICES:,}, got {triangles}")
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


def outline_mesh(loops: Sequence[np.ndarray], edge_length: float, nodes: Optional[Sequence[np.ndarray]] = None,
                 smoothing: int = 4) -> Mesh:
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
        A bad edge length, a mesh that would have more than `MAX_MESH_VERTICES`
        vertices (checked before anything is allocated), or an outline that
        does not triangulate.
    """
    if not (edge_length > 0 and math.isfinite(edge_length)):
        raise MeshingError(f"outline_mesh: edge length must be a positive number, got {edge_length}")
    check_mesh_size(loops, edge_length, nodes)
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


def estimate_mesh_vertices(loops: Sequence[np.ndarray], edge_length: float,
                           nodes: Optional[Sequence[np.ndarray]] = None) -> float:
    """About how many vertices `outline_mesh` makes of these loops, from their lengths and area alone.

    Boundary: each loop cut into pieces of about the edge length h between its
    nodes, ``max(3, L_k / h + nodes_k)`` (each piece rounds up by one point at
    most); interior: one hexagonal-grid point per cell of ``h^2 sqrt(3) / 2``,
    ``A / (h^2 sqrt(3) / 2)`` with A the outline's area less its holes'. So
    it is an upper bound: the mesh has fewer vertices, by the grid points kept
    0.55 h off the loops, about ``0.5 L / h`` to ``1.2 L / h`` for L the loops'
    length (a square 30 edges across: estimate 1,163, mesh 1,033). Nothing of
    the mesh's size is allocated.

    Parameters
    ----------
    loops : list of (m_k, 2) arrays
        The outline, then its holes.
    edge_length : float
    nodes : list of (m_k,) bool arrays, optional
        As for `outline_mesh`: points that must become vertices.

    Returns
    -------
    estimate : float
        Possibly ``inf`` (an edge length too small to count with).
    """
    h = float(edge_length)
    marks, lengths, area = _mesh_terms(loops, nodes)
    with np.errstate(over="ignore"):
        boundary = float(np.maximum(3.0, lengths / h + marks).sum())
        return boundary + area / h / h / HEX_CELL


def _mesh_terms(loops, nodes):
    """Per loop its node count and length (arrays), and the filled area (the outline's less the holes')."""
    marks, lengths, area = [], [], 0.0
    for k, loop in enumerate(loops):
        loop = np.asarray(loop, dtype=float)
        marks.append(1 if nodes is None else max(1, int(np.count_nonzero(nodes[k]))))
        lengths.append(closed_arc_length(loop)[1])
        # About the first point: the shoelace of a tiny loop far from the origin cancels to noise otherwise.
        size = abs(polygon_area(loop - loop[0])) if len(loop) >= 3 else 0.0
        area += size if k == 0 else -size
    return np.array(marks, dtype=float), np.array(lengths, dtype=float), max(area, 0.0)


def check_mesh_size(loops: Sequence[np.ndarray], edge_length: float, nodes: Optional[Sequence[np.ndarray]] = None) -> None:
    """Refuse an outline whose mesh would have more than `MAX_MESH_VERTICES` vertices (before meshing it).

    Raises
    ------
    MeshingError
        Naming the estimate, the limit, the outline's size and an edge length
        that would fit, or, when the nodes alone are over the limit, saying to
        simplify the path.
    """
    estimate = estimate_mesh_vertices(loops, edge_length, nodes)
    if estimate <= MAX_MESH_VERTICES:
        return
    extent = np.ptp(np.asarray(loops[0], dtype=float), axis=0)
    about = f"{estimate:,.0f}" if estimate < 1e15 else f"{estimate:.3g}"
    head = (f"outline_mesh: at edge length {edge_length:.3g} this outline ({extent[0]:.3g} x {extent[1]:.3g}) "
            f"would make a mesh of about {about} vertices, over the limit of {MAX_MESH_VERTICES:,}")
    fits = shortest_edge_length(loops, nodes)
    if fits is None:
        marks, _, _ = _mesh_terms(loops, nodes)
        raise MeshingError(f"{head} (hint: its {int(marks.sum()):,} nodes alone are too many: simplify the path, "
                           "e.g. Inkscape's Path > Simplify)")
    hint = f"a longer edge length: {_round_up(fits)} or more"
    raise MeshingError(f"{head} (hint: {hint})", "mesh.edge_length", hint=hint, edge=_round_up(fits))


def shortest_edge_length(loops: Sequence[np.ndarray], nodes: Optional[Sequence[np.ndarray]] = None) -> Optional[float]:
    """An edge length at which `estimate_mesh_vertices` is surely within `MAX_MESH_VERTICES`.

    Solves ``N + L / h + A / (h^2 sqrt(3) / 2) = limit`` for h, with N the
    nodes plus 3 a loop (what ``max(3, ...)`` adds at most) and L the loops'
    length: the estimate at that h is at most the limit.

    Returns
    -------
    edge_length : float or None
        None when the nodes alone are over the limit.
    """
    marks, lengths, area = _mesh_terms(loops, nodes)
    spare = MAX_MESH_VERTICES - float(marks.sum()) - 3.0 * len(marks)
    if not spare > 0:
        return None
    a, b = area / HEX_CELL, float(lengths.sum())
    root = b + math.sqrt(b * b + 4.0 * a * spare)
    if not root > 0:
        return None  # loops of no length and no area: only their nodes count
    # a x^2 + b x - spare = 0 for x = 1/h, in the form that does not cancel.
    return root / (2.0 * spare)


def _round_up(value):
    """Two significant digits, rounded up (an edge length to suggest that surely fits)."""
    scale = 10.0 ** (math.floor(math.log10(value)) - 1)
    return f"{math.ceil(value / scale) * scale:.3g}"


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
    _flip_to_delaunay(tri, spacing)
    faces = tri.array()
    points, faces = _drop_unused(points, faces, used)
    for _ in range(smoothing):
        points = _smooth_interior(points, faces, nb)
        tri = FlipTriangulation(points, faces)
        _flip_to_delaunay(tri, spacing)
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


def _flip_to_delaunay(tri, spacing):
    """`FlipTriangulation.flip_to_delaunay` within `MAX_FLIP_TESTS`, else a `MeshingError`."""
    if not tri.flip_to_delaunay(MAX_FLIP_TESTS):
        raise MeshingError(f"outline_mesh: at edge length {spacing:.3g} the outline is too long and thin to mesh: "
                           f"its triangles need more than {MAX_FLIP_TESTS:,} flip tests (hint: a longer edge "
                           "length, or the part split in shorter pieces)")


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

    The grid is centred on the outline's bounding box, but only the stretches of
    each row inside the loops are laid out (where the row crosses them), so the
    work follows the outline's area and length, not its bounding box. Which
    points are inside is decided exactly as `outline_geometry.inside_loops`
    does (the same crossings, an odd count to the right), and which are too near
    a loop exactly as `outline_geometry.distance_to_loops` would (the same
    distances, to the edges near enough to matter).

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
    a = np.vstack(boundaries)
    b = np.vstack([np.roll(loop, -1, axis=0) for loop in boundaries])
    row, cross = _row_crossings(a, b, center[1], dy, rows)
    if len(row) == 0:
        return np.zeros((0, 2))
    # Sorted by row, then x: every row crosses the loops an even number of times, so the inside stretches
    # are the pairs (0, 1), (2, 3), ... of the whole sorted list.
    order = np.lexsort((cross, row))
    row, cross = row[order], cross[order]
    start_row, start_x, end_x = row[0::2], cross[0::2], cross[1::2]
    shift = np.where(start_row % 2 == 1, 0.5 * spacing, 0.0)
    # Columns of each stretch, one more each side than its ends (rounding), within the grid.
    first = np.maximum(np.ceil((start_x - center[0] - shift) / spacing) - 1, -cols).astype(np.int64)
    last = np.minimum(np.floor((end_x - center[0] - shift) / spacing) + 1, cols).astype(np.int64)
    count = np.maximum(last - first + 1, 0)
    stretch = np.repeat(np.arange(len(first)), count)
    c = first[stretch] + (np.arange(len(stretch)) - np.repeat(np.cumsum(count) - count, count))
    r = start_row[stretch]
    # Neighbouring stretches may share a column: each grid point once, in row-major order.
    order = np.lexsort((c, r))
    r, c = r[order], c[order]
    once = np.ones(len(r), dtype=bool)
    once[1:] = (r[1:] != r[:-1]) | (c[1:] != c[:-1])
    r, c = r[once], c[once]
    # The same arithmetic as a full grid's `center + c * spacing + shift` (so the same bits).
    xs = center[0] + c * spacing + np.where(r % 2 == 1, 0.5 * spacing, 0.0)
    ys = center[1] + r * dy
    pts = np.stack([xs, ys], axis=1)
    pts = pts[_inside(row, cross, r, xs)]
    if len(pts):
        pts = pts[_clear_of_loops(pts, a, b, LOOP_CLEARANCE * spacing, spacing)]
    return pts


def _row_crossings(a, b, y0, dy, rows):
    """Where the grid's rows ``y0 + r dy`` (``|r| <= rows``) cross the edges a -> b.

    The crossing test and its x are `outline_geometry.inside_loops`'s:
    ``(ay > y) != (by > y)`` and ``ax + (y - ay) (bx - ax) / (by - ay)``.

    Returns
    -------
    row : (k,) int array
    x : (k,) float array
    """
    low = np.minimum(a[:, 1], b[:, 1])
    high = np.maximum(a[:, 1], b[:, 1])
    # Rows each edge may cross, one more each way than its ends (rounding); the exact test picks among them.
    first = np.maximum(np.floor((low - y0) / dy) - 1, -rows)
    last = np.minimum(np.ceil((high - y0) / dy) + 1, rows)
    count = np.maximum(last - first + 1, 0).astype(np.int64)
    edge = np.repeat(np.arange(len(a)), count)
    r = first.astype(np.int64)[edge] + (np.arange(len(edge)) - np.repeat(np.cumsum(count) - count, count))
    y = y0 + r * dy
    ax, ay, bx, by = a[edge, 0], a[edge, 1], b[edge, 0], b[edge, 1]
    crosses = (ay > y) != (by > y)
    ax, ay, bx, by, y, r = ax[crosses], ay[crosses], bx[crosses], by[crosses], y[crosses], r[crosses]
    return r, ax + (y - ay) * (bx - ax) / (by - ay)


def _inside(row, cross, r, x):
    """Whether each point (row r, x) has an odd number of its row's crossings to its right.

    Parameters
    ----------
    row, cross : (k,) arrays
        The crossings, sorted by row, then x.
    r, x : (q,) arrays
        The points.
    """
    # Crossings at or left of x in its row: those of rows before it, subtracted from those up to x.
    both_row = np.concatenate([row, r])
    both_x = np.concatenate([cross, x])
    is_point = np.concatenate([np.zeros(len(row), dtype=bool), np.ones(len(r), dtype=bool)])
    order = np.lexsort((is_point, both_x, both_row))  # a crossing equal to x counts as left of it
    upto = np.cumsum(~is_point[order])
    at_or_left = np.empty(len(both_row), dtype=np.int64)
    at_or_left[order] = upto
    before_row = np.searchsorted(row, r, side="left")
    left = at_or_left[len(row):] - before_row
    right = (np.searchsorted(row, r, side="right") - before_row) - left
    return right % 2 == 1


def _clear_of_loops(points, a, b, clearance, spacing):
    """Whether each point is farther than `clearance` from every edge a -> b.

    Distances are `outline_geometry.distance_to_loops`'s, computed only for the
    edges that could be that near: a k-d tree of points along every edge, at
    most an edge length apart, finds them.
    """
    ab = b - a
    length2 = np.maximum((ab * ab).sum(-1), 1e-300)
    length = np.sqrt((ab * ab).sum(-1))
    # Marks along every edge no more than `spacing` apart: any point of an edge is within spacing / 2 of one.
    pieces = np.maximum(np.ceil(length / spacing), 1).astype(np.int64)
    edge = np.repeat(np.arange(len(a)), pieces)
    t = (np.arange(len(edge)) - np.repeat(np.cumsum(pieces) - pieces, pieces) + 0.5) / pieces[edge]
    marks = a[edge] + t[:, None] * ab[edge]
    # Farther than this from every mark is farther than `clearance` from every edge, rounding included.
    scale = float(np.abs(np.vstack([points, a])).max())
    reach = (clearance + 0.5 * spacing) * (1 + 1e-9) + 1e-12 * scale
    near = cKDTree(points).sparse_distance_matrix(cKDTree(marks), reach, output_type="ndarray")
    p, e = points[near["i"]], edge[near["j"]]
    ap = p - a[e]
    t = np.clip((ap * ab[e]).sum(-1) / length2[e], 0.0, 1.0)
    nearest = a[e] + t[..., None] * ab[e]
    d = np.linalg.norm(p - nearest, axis=-1)
    clear = np.ones(len(points), dtype=bool)
    clear[near["i"][d <= clearance]] = False
    return clear
