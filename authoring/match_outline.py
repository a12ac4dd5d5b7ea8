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
* A loop drawn mirrored (Inkscape's Flip Horizontal: the part turned over)
  is matched onto the mirrored mesh: the drawn loops are reflected x -> -x
  (`mirror_loops`), matched as above, and the result reflected back, so every
  triangle is reflected alike (all clockwise). `mirror_evidence` decides
  which reading a view's outline is: the shape first (a mirror image that
  fits far better than the outline itself), then, for a shape that fits both
  alike (an ellipse), the nodes (the drawn start fits its mirrored reading
  without a turn while the plain one needs a half turn), then the element's
  transform (a flip Inkscape kept as ``scale(-1,1)``).
"""
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .arap_deform import ArapDeform, arap_deform_precompute, flipped_triangles
from .outline_geometry import closed_arc_length, point_at_arc_length
from .polygon_mesh import Mesh

# Shift-vertex pairs `best_cyclic_shift` compares at once (each shift's cost is the same for any split).
SHIFT_PAIRS_AT_ONCE = 1 << 18
# An outline is read as drawn mirrored on its shape alone when the mirror image's residual (centred,
# scaled, best turn, best start) is under this share of its own: a foot turned the other way fits its
# mirror image 10 to 100 times better, a squashed or turned part both about alike.
MIRROR_FIT_RATIO = 0.25
# ... and only when the plain reading's residual (per vertex, of the unit RMS radius squared) is over
# this, a 14% RMS misfit: below it the outline fits as drawn nearly as well, and the nodes decide. The
# pebble sample's far flipper, drawn as a mirror image in its left view, is at 0.0096 and stays as drawn.
MIRROR_PLAIN_FLOOR = 0.02


class MatchError(ValueError):
    """A drawn outline that cannot be laid onto the mesh without flipping triangles.

    Attributes
    ----------
    flipped : (k,) int array
        The triangles that came out clockwise.
    vertices : (n, 2) array
        The best attempt.
    """

    def __init__(self, message: str, flipped: np.ndarray, vertices: np.ndarray) -> None:
        super().__init__(message)
        self.flipped = flipped
        self.vertices = vertices


def match_outline(mesh: Mesh, drawn_loops: Sequence[tuple[np.ndarray, np.ndarray]], deform: Optional[ArapDeform] = None,
                  iterations: int = 30, by_arc_length: bool = False, mirrored: bool = False) -> np.ndarray:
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
    mirrored : bool
        The loops are drawn mirrored (the part turned over): the mesh is laid
        onto their mirror image (`mirror_loops`) and the result reflected
        back, so every triangle comes out clockwise.

    Returns
    -------
    vertices : (n, 2) array
        With `mirrored`, every triangle clockwise.

    Raises
    ------
    MatchError
        Some triangle is flipped even after the ARAP interior (with
        `mirrored`: some triangle is not reflected like the rest); its
        `vertices` are in the drawing's frame either way.
    ValueError
        The number of loops differs.
    """
    if mirrored:
        try:
            return match_outline(mesh, mirror_loops(drawn_loops), deform, iterations, by_arc_length) * MIRROR
        except MatchError as e:
            raise MatchError(str(e), e.flipped, e.vertices * MIRROR) from None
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


# The reflection a mirrored outline is read through: x -> -x (Inkscape's Flip Horizontal, a turn about the vertical axis).
MIRROR = np.array([-1.0, 1.0])


def mirror_loops(drawn_loops: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Drawn loops reflected x -> -x, each turned back to its direction and still starting at its first node.

    Parameters
    ----------
    drawn_loops : list of (points, nodes)
        (m, 2) dense closed polylines and (m,) bool node marks, oriented as
        `match_outline` wants them.

    Returns
    -------
    mirrored : list of (points, nodes)
        Same orientation as the input (the reflection reverses it; the points
        after the first are put back in reverse order).
    """
    out = []
    for points, nodes in drawn_loops:
        points = np.asarray(points, dtype=float) * MIRROR
        nodes = np.asarray(nodes, dtype=bool)
        out.append((np.vstack([points[:1], points[:0:-1]]), np.concatenate([nodes[:1], nodes[:0:-1]])))
    return out


@dataclass
class MirrorEvidence:
    """How a view's outline reads against the base mesh: as drawn, or mirrored (`mirror_evidence`).

    Attributes
    ----------
    mirrored : bool
    reason : str
        "shape", "nodes", "transform" or "" (as drawn, nothing says otherwise).
    plain_fit, mirror_fit : float
        Residual of the best fit of the outline and of its mirror image onto
        the mesh's boundary, per vertex, shapes centred and scaled to unit RMS
        radius (0 is the same shape, up to 4).
    """

    mirrored: bool
    reason: str
    plain_fit: float
    mirror_fit: float


# `mirror_evidence`'s search of the best start, plain and mirrored: 120 starts then 16 between two
# (against 360 and 64 for the match itself). Its costs only need to tell a fit four times better;
# a third of the time (the parade drawing from outlines alone: 3.9 -> 2.6 s with the node fits).
EVIDENCE_COARSE = 120
EVIDENCE_FINE = 16


def mirror_evidence(mesh: Mesh, drawn_loops: Sequence[tuple[np.ndarray, np.ndarray]],
                    transform_flipped: bool = False) -> MirrorEvidence:
    """Whether newly drawn loops are the mirror image of the mesh's outline (the part turned over).

    Parameters
    ----------
    mesh : toon25d.authoring.Mesh
    drawn_loops : list of (points, nodes)
        As `match_outline` takes them (same count as the mesh's loops).
    transform_flipped : bool
        The element's transform flips it where the base view's does not
        (Inkscape keeps a flipped ellipse as ``scale(-1,1)``).

    Returns
    -------
    evidence : MirrorEvidence
    """
    mirrored_loops = mirror_loops(drawn_loops)
    plain = mirror = 0.0
    count = 0
    for idx, (points, _), (m_points, _) in zip(mesh.loops, drawn_loops, mirrored_loops):
        own = mesh.vertices[idx]
        cum, total = closed_arc_length(own)
        u = cum / total
        # The two fits are compared by a factor (MIRROR_FIT_RATIO): a coarser search of the start does.
        plain += _shift_fit(own, points, u, EVIDENCE_COARSE, EVIDENCE_FINE)[1]
        mirror += _shift_fit(own, m_points, u, EVIDENCE_COARSE, EVIDENCE_FINE)[1]
        count += len(idx)
    plain, mirror = plain / count, mirror / count
    if plain > MIRROR_PLAIN_FLOOR and mirror < MIRROR_FIT_RATIO * plain:
        return MirrorEvidence(True, "shape", plain, mirror)
    if mirror > MIRROR_PLAIN_FLOOR and plain < MIRROR_FIT_RATIO * mirror:
        return MirrorEvidence(False, "", plain, mirror)
    # A shape that fits both ways (an ellipse flipped): the nodes say which way it was drawn.
    votes = []
    for idx, params, (points, nodes), (m_points, m_nodes) in zip(mesh.loops, mesh.loop_params, drawn_loops,
                                                                 mirrored_loops):
        as_drawn = _start_fit(mesh.vertices[idx], params, points, nodes)
        as_mirrored = _start_fit(mesh.vertices[idx], params, m_points, m_nodes)
        if as_drawn is not None and as_mirrored is not None:
            votes.append(_fits_at_start(*as_mirrored) and not _fits_at_start(*as_drawn) and as_drawn[1] > 60.0)
    if votes and all(votes):
        return MirrorEvidence(True, "nodes", plain, mirror)
    if transform_flipped and not votes:
        return MirrorEvidence(True, "transform", plain, mirror)
    return MirrorEvidence(False, "", plain, mirror)


def _fits_at_start(cost, turn):
    """A start that fits its base nodes without a turn (the thresholds of `start_node_offset`)."""
    return turn < 30.0 and cost < 0.05


def _start_fit(mesh_points, params, points, nodes):
    """(cost per node, turn in degrees) of the drawn start against the base nodes, or None where the counts differ."""
    fits = _node_fits(mesh_points, params, points, nodes)
    if fits is None:
        return None
    costs, turns = fits
    return costs[0] / len(costs), turns[0]


def loop_node_count(params: np.ndarray) -> int:
    """How many drawing nodes a mesh loop was made from (its parameters run over 0 .. count)."""
    return int(np.floor(np.max(params))) + 1


def match_loop(mesh_points: np.ndarray, params: np.ndarray, points: np.ndarray, nodes: np.ndarray,
               by_arc_length: bool = False) -> np.ndarray:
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


def snap_to_nodes(s: np.ndarray, node_s: np.ndarray, total: float) -> np.ndarray:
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


def best_cyclic_shift(mesh_points: np.ndarray, points: np.ndarray, u: np.ndarray, coarse: int = 360, fine: int = 64,
                      turn_penalty: float = 1e-3) -> float:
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
    return _shift_fit(mesh_points, points, u, coarse, fine, turn_penalty)[0]


def _shift_fit(mesh_points, points, u, coarse=360, fine=64, turn_penalty=1e-3):
    """`best_cyclic_shift` and the fit's cost there: (shift, cost), cost summed over the b vertices."""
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
    refined = cost(refine)
    k = int(np.argmin(refined))
    return float(np.mod(refine[k], 1.0)), float(refined[k])


def start_node_offset(mesh_points: np.ndarray, params: np.ndarray, points: np.ndarray, nodes: np.ndarray) -> int:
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
    fits = _node_fits(mesh_points, params, points, nodes)
    if fits is None:
        return 0
    costs, turns = fits
    n = len(costs)
    # A shifted start looks like the same shape turned: flag it only when some other start fits well
    # without a turn while the drawn start needs a big one (a squashed or turned part needs neither).
    good = [k for k in range(1, n) if turns[k] < 30.0 and costs[k] < 0.05 * n]
    if good and turns[0] > 60.0:
        return min(good, key=lambda k: costs[k])
    return 0


def _node_fits(mesh_points, params, points, nodes):
    """Fit of the drawn nodes to the base loop's nodes under every cyclic renumbering.

    Returns
    -------
    fits : tuple of ((k,) array, (k,) array) or None
        Residual (summed over the k nodes, both centred and scaled, best
        turn) and that turn in degrees, for renumbering 0 (as drawn) to k-1;
        None where the node counts differ or there are under 3 nodes.
    """
    params = np.asarray(params)
    nodes = np.asarray(nodes, dtype=bool).copy()
    nodes[0] = True
    base_nodes = np.asarray(mesh_points)[np.isclose(params, np.round(params))]
    drawn = np.asarray(points)[nodes]
    if len(base_nodes) != len(drawn) or len(drawn) < 3:
        return None

    def norm(p):
        p = p - p.mean(axis=0)
        return p / max(float(np.sqrt((p ** 2).sum(axis=1).mean())), 1e-300)

    b = norm(base_nodes)
    # A renumbering moves no point, so the drawn nodes are centred and scaled once; every
    # renumbering at once, a few rows at a time (each row is the n nodes of one start).
    m = norm(drawn)
    n = len(m)
    rows = max(1, SHIFT_PAIRS_AT_ONCE // n)
    dot, cross = np.empty(n), np.empty(n)
    for k0 in range(0, n, rows):
        starts = np.arange(k0, min(n, k0 + rows))
        moved = m[(starts[:, None] + np.arange(n)[None]) % n]  # (rows, n, 2): the nodes from each start
        dot[starts] = (moved * b[None]).sum(axis=(1, 2))
        cross[starts] = (b[None, :, 0] * moved[..., 1] - b[None, :, 1] * moved[..., 0]).sum(axis=1)
    return 2 * n - 2 * np.hypot(dot, cross), np.abs(np.degrees(np.arctan2(cross, dot)))
