"""Matching a newly drawn outline onto an existing mesh: boundary correspondence, then an ARAP interior.

Design notes
------------
* Loops are paired in order (the outline, then its holes; several outlines
  in turn). Each drawn loop is a dense closed polyline with node marks (the
  drawing's path nodes), oriented like the mesh's loop (outline
  counter-clockwise, holes clockwise) and starting at its first node.
* When a drawn loop has as many nodes as the mesh's loop was made from, each
  boundary vertex keeps its place between the same two nodes (the fraction of
  the way by arc length): node i goes to node i. Otherwise every boundary
  vertex keeps its arc-length fraction of the loop, turned by the cyclic
  shift that best fits the two outlines (centred and scaled, never mirrored):
  360 shifts, then a finer search around the best.
* The interior follows as-rigidly-as-possible with the boundary held
  (`arap_deform`); a triangle that still comes out flipped is reported, not
  hidden.
"""
import numpy as np

from .arap_deform import arap_deform_precompute, flipped_triangles
from .outline_geometry import closed_arc_length, point_at_arc_length

# Shift-vertex pairs `best_cyclic_shift` compares at once (each shift's cost is the same for any split).
SHIFT_PAIRS_AT_ONCE = 1 << 18


class MatchError(ValueError):
    """A drawn outline that cannot be laid onto the mesh without flipping triangles.

    Attributes
    ----------
    flipped : (k,) int array
        The triangles that came out clockwise.
    vertices : (n, 2) array
        The best attempt.
    """

    def __init__(self, message, flipped, vertices):
        super().__init__(message)
        self.flipped = flipped
        self.vertices = vertices


def match_outline(mesh, drawn_loops, deform=None, iterations=30, by_arc_length=False):
    """Vertices of `mesh` laid onto newly drawn loops.

    Parameters
    ----------
    mesh : toon25d.authoring.Mesh
        With `loops` and `loop_params` (see `polygon_mesh.Mesh`).
    drawn_loops : list of (points, nodes)
        One per mesh loop, in the same order: ``points`` (m, 2) dense closed
        polyline in the mesh loop's direction, ``nodes`` (m,) bool marks of
        its nodes (the first point is one).
    deform : ArapDeform, optional
        `arap_deform_precompute(mesh.vertices, mesh.triangles, boundary)`, to
        reuse across views.
    iterations : int
        ARAP rounds for the interior.
    by_arc_length : bool
        Match every loop by arc length with the best cyclic shift even where
        the node counts agree (for mirrored outlines, whose nodes run backwards).

    Returns
    -------
    vertices : (n, 2) array

    Raises
    ------
    MatchError
        Some triangle is flipped even after the ARAP interior.
    ValueError
        The number of loops differs.
    """
    if len(drawn_loops) != len(mesh.loops):
        raise ValueError(f"match_outline: the mesh has {len(mesh.loops)} boundary loops, the drawing {len(drawn_loops)}")
    boundary = np.concatenate(mesh.loops)
    placed = np.concatenate([
        match_loop(mesh.vertices[idx], params, points, nodes, by_arc_length)
        for idx, params, (points, nodes) in zip(mesh.loops, mesh.loop_params, drawn_loops)])
    if deform is None:
        deform = arap_deform_precompute(mesh.vertices, mesh.triangles, boundary)
    order = np.argsort(boundary)
    pins = placed[order][np.searchsorted(boundary[order], deform.pinned)]
    vertices = deform.solve(pins, iterations=iterations)
    flipped = flipped_triangles(vertices, mesh.triangles)
    if len(flipped):
        # ARAP untangles slowly where the outline bends hard: give it longer before giving up.
        vertices = deform.solve(pins, iterations=8 * iterations, initial=vertices)
        flipped = flipped_triangles(vertices, mesh.triangles)
    if len(flipped) and not by_arc_length:
        # Nodes that agree in number but not in place (a view redrawn from scratch): by arc length instead.
        try:
            return match_outline(mesh, drawn_loops, deform, iterations, by_arc_length=True)
        except MatchError:
            pass
    if len(flipped):
        raise MatchError(f"match_outline: {len(flipped)} of {len(mesh.triangles)} triangles flip", flipped, vertices)
    return vertices


def loop_node_count(params):
    """How many drawing nodes a mesh loop was made from (its parameters run over 0 .. count)."""
    return int(np.floor(np.max(params))) + 1


def match_loop(mesh_points, params, points, nodes, by_arc_length=False):
    """Where each boundary vertex of one mesh loop lands on a drawn loop.

    Parameters
    ----------
    mesh_points : (b, 2) array
        The mesh loop's vertices, in order.
    params : (b,) array
        Their places on the loop they were made from (node index + fraction).
    points : (m, 2) array
        The drawn loop, dense, in the same direction.
    nodes : (m,) bool array

    Returns
    -------
    placed : (b, 2) array
    """
    points = np.asarray(points, dtype=float)
    nodes = np.asarray(nodes, dtype=bool).copy()
    nodes[0] = True
    cum, total = closed_arc_length(points)
    node_s = cum[nodes]
    if not by_arc_length and len(node_s) == loop_node_count(params):
        k = np.floor(params).astype(int)
        t = params - k
        piece = np.diff(np.append(node_s, total))
        return point_at_arc_length(points, node_s[k] + t * piece[k])
    own_cum, own_total = closed_arc_length(mesh_points)
    u = own_cum / own_total
    shift = best_cyclic_shift(mesh_points, points, u)
    return point_at_arc_length(points, snap_to_nodes((u + shift) * total, node_s, total))


def snap_to_nodes(s, node_s, total):
    """Arc positions with the nearest one to each drawn node moved onto it (so corners stay sharp).

    Parameters
    ----------
    s : (b,) array
        Increasing arc positions of the boundary vertices (one turn, any start).
    node_s : (k,) array
        Arc positions of the drawing's nodes, in [0, total).
    total : float

    Returns
    -------
    s : (b,) array
        Still increasing; a vertex moves only between its neighbours, and only once.
    """
    s = np.array(s, dtype=float)
    b = len(s)
    taken = np.zeros(b, dtype=bool)
    for node in node_s:
        # The node's position in the unwrapped turn that starts at s[0].
        x = s[0] + np.mod(node - s[0], total)
        i = int(np.argmin(np.abs(s - x)))
        if abs(s[0] + total - x) < abs(s[i] - x):
            i, x = 0, x - total  # just before vertex 0, one turn round
        lo = s[i - 1] if i > 0 else s[-1] - total
        hi = s[i + 1] if i + 1 < b else s[0] + total
        if not taken[i] and lo < x < hi:
            s[i] = x
            taken[i] = True
    return s


def best_cyclic_shift(mesh_points, points, u, coarse=360, fine=64, turn_penalty=1e-3):
    """The arc-length shift (a fraction of the loop) that best lays one loop onto another.

    Both are centred and scaled to unit RMS radius and the best rotation
    between them is factored out (Procrustes, never a reflection), so a part
    drawn bigger, elsewhere or turned still finds its start. A small penalty
    on the turn breaks the ties of round shapes toward the least turn.

    Parameters
    ----------
    mesh_points : (b, 2) array
    points : (m, 2) array
    u : (b,) array
        Arc-length fractions of the mesh loop's vertices.

    Returns
    -------
    shift : float
        In [0, 1).
    """
    _, total = closed_arc_length(points)

    def normalized(p):
        p = p - p.mean(axis=-2, keepdims=True)
        return p / np.maximum(np.sqrt((p ** 2).sum(axis=-1).mean(axis=-1)), 1e-300)[..., None, None]

    base = normalized(mesh_points[None])[0]

    def cost(shifts):
        # A few shifts at a time: the (shifts, vertices, 2) temporaries stay near 4 MB for a long loop.
        rows = max(1, SHIFT_PAIRS_AT_ONCE // len(u))
        return np.concatenate([cost_of(shifts[k:k + rows]) for k in range(0, len(shifts), rows)])

    def cost_of(shifts):
        moved = normalized(point_at_arc_length(points, ((u[None] + shifts[:, None]) * total).ravel())
                           .reshape(len(shifts), len(u), 2))
        dot = (moved * base).sum(axis=(1, 2))
        cross = (base[None, :, 0] * moved[..., 1] - base[None, :, 1] * moved[..., 0]).sum(axis=1)
        best_fit = np.hypot(dot, cross)  # sum of |b|^2 and |m|^2 minus twice this is the residual
        turn = 1.0 - dot / np.maximum(best_fit, 1e-300)
        return 2.0 * len(u) - 2.0 * best_fit + turn_penalty * len(u) * turn

    grid = np.arange(coarse) / coarse
    best = grid[int(np.argmin(cost(grid)))]
    refine = best + (np.arange(-fine, fine + 1) / fine) / coarse
    return float(np.mod(refine[int(np.argmin(cost(refine)))], 1.0))


def start_node_offset(mesh_points, params, points, nodes):
    """Whether a drawn loop with the base loop's node count seems to start at another node.

    The drawn nodes are compared with the mesh loop's nodes under every cyclic
    renumbering (both centred and scaled, the best rotation factored out). A
    renumbering that fits far better than the drawn one means node i was not
    drawn where node i of the base view is, and the part will spin between the
    views.

    Returns
    -------
    offset : int
        0 when the drawn start fits (or the outline is too round to tell),
        else the renumbering that fits best.
    """
    params = np.asarray(params)
    nodes = np.asarray(nodes, dtype=bool).copy()
    nodes[0] = True
    base_nodes = np.asarray(mesh_points)[np.isclose(params, np.round(params))]
    drawn = np.asarray(points)[nodes]
    if len(base_nodes) != len(drawn) or len(drawn) < 3:
        return 0

    def norm(p):
        p = p - p.mean(axis=0)
        return p / max(float(np.sqrt((p ** 2).sum(axis=1).mean())), 1e-300)

    b = norm(base_nodes)
    costs, turns = [], []
    for k in range(len(drawn)):
        m = norm(np.roll(drawn, -k, axis=0))
        dot, cross = (m * b).sum(), (b[:, 0] * m[:, 1] - b[:, 1] * m[:, 0]).sum()
        costs.append(2 * len(b) - 2 * np.hypot(dot, cross))
        turns.append(abs(np.degrees(np.arctan2(cross, dot))))
    costs, turns = np.array(costs), np.array(turns)
    # A shifted start looks like the same shape turned: flag it only when some other start fits well
    # without a turn while the drawn start needs a big one (a squashed or turned part needs neither).
    good = [k for k in range(1, len(drawn)) if turns[k] < 30.0 and costs[k] < 0.05 * len(b)]
    if good and turns[0] > 60.0:
        return min(good, key=lambda k: costs[k])
    return 0
