"""The boundary loops of a triangle mesh, and their nesting into outlines and holes."""
from collections.abc import Sequence

import numpy as np
import shapely

from .outline_geometry import distance_to_loops, inside_loops, polygon_area

# The most loops `nest_loops` takes at once: a part of more subpaths than this is not a character's
# part, each of its outlines is meshed on its own (milliseconds each), and rings nested n deep make
# n (n - 1) / 2 pairs to test (half a million here, a second or so).
MAX_LOOPS = 1_000


def boundary_loops(triangles: np.ndarray) -> list[np.ndarray]:
    """Closed chains of boundary edges (edges with one triangle), in their triangles' direction.

    Parameters
    ----------
    triangles : (F, 3) int array
        Consistently oriented (counter-clockwise).

    Returns
    -------
    loops : list of int arrays
        Vertex indices of each loop in order; for a counter-clockwise mesh an
        outline runs counter-clockwise and a hole clockwise. Each loop starts at
        its smallest vertex index; loops are sorted by that index.
    """
    triangles = np.asarray(triangles, dtype=np.int64)
    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    pairs = {(int(a), int(b)) for a, b in directed}
    nxt = {}
    for a, b in sorted(pairs):
        if (b, a) not in pairs:
            # A vertex where two loops touch has two outgoing boundary edges; keep the first (sorted).
            nxt.setdefault(a, b)
    loops, seen = [], set()
    for start in sorted(nxt):
        if start in seen:
            continue
        loop, v = [], start
        while v not in seen and v in nxt:
            seen.add(v)
            loop.append(v)
            v = nxt[v]
        if len(loop) >= 3:
            loops.append(np.array(loop, dtype=np.int64))
    return loops


class LoopLimitError(ValueError):
    """More loops than `nest_loops` takes (`MAX_LOOPS`)."""


def nest_loops(loops: Sequence[np.ndarray], rule: str = "evenodd") -> list[tuple[int, list[int]]]:
    """Group closed polylines into outlines with their holes, by a fill rule.

    Parameters
    ----------
    loops : list of (m_k, 2) arrays
        Closed polylines that do not cross one another.
    rule : {"evenodd", "nonzero"}
        SVG's fill rules: "evenodd" fills what is inside an odd number of
        loops; "nonzero" fills where the loops' windings (counter-clockwise
        +1, clockwise -1) do not sum to zero, so a loop inside another that
        runs the same way is no hole.

    Returns
    -------
    polygons : list of (outline index, list of hole indices)
        In the order of the outlines' first appearance; holes in their order.
        A loop that bounds nothing (filled on both sides, or on neither) is
        left out.

    Raises
    ------
    LoopLimitError
        More than `MAX_LOOPS` loops.

    Notes
    -----
    Loop b lies inside loop a when b's first point is inside a (even-odd).
    Where that point lies on a (loops that touch there) the test is rounding:
    if it says outside, or says each of two loops is inside the other, b is
    judged again at the first of its points and edge midpoints off a; a loop
    drawn over another (every such point on it) counts as inside the one drawn
    first. So a shape drawn twice is an outline with itself for a hole under
    "evenodd" (which touches itself: refused where the polygons are checked),
    and one outline under "nonzero" when both copies run the same way. Only
    the loops whose bounding box holds the point are tested, so loops side by
    side cost a tree query, not a test a pair.
    """
    if rule not in ("evenodd", "nonzero"):
        raise ValueError(f"nest_loops: rule must be 'evenodd' or 'nonzero', got {rule!r}")
    n = len(loops)
    if n > MAX_LOOPS:
        raise LoopLimitError(f"{n:,} subpaths (outlines and holes) in one part, over the limit of {MAX_LOOPS:,} "
                             "(hint: split the part, or join its pieces, e.g. Inkscape's Path > Union)")
    loops = [np.asarray(loop, dtype=float) for loop in loops]
    sign = np.array([1 if polygon_area(loop) > 0 else -1 for loop in loops], dtype=np.int64)
    outer, inner = _containing_pairs(loops)  # loop inner[k] lies inside loop outer[k]
    depth = np.bincount(inner, minlength=n)
    if rule == "evenodd":
        filled_in = depth % 2 == 0  # the region just inside loop b
        filled_out = ~filled_in
    else:
        around = np.bincount(inner, weights=sign[outer], minlength=n).astype(np.int64)
        filled_in = around + sign != 0
        filled_out = around != 0
    is_outline = filled_in & ~filled_out
    outlines = [int(b) for b in np.flatnonzero(is_outline)]
    polygons = {b: [] for b in outlines}
    # A hole goes to the innermost outline around it (the first such in index order on a tie).
    keep = is_outline[outer] & (filled_out & ~filled_in)[inner]
    owner, hole = outer[keep], inner[keep]
    order = np.lexsort((owner, -depth[owner], hole))
    owner, hole = owner[order], hole[order]
    first = np.ones(len(hole), dtype=bool)
    first[1:] = hole[1:] != hole[:-1]
    for a, b in zip(owner[first], hole[first]):
        polygons[int(a)].append(int(b))
    return [(a, polygons[a]) for a in outlines]


def _containing_pairs(loops):
    """Every pair (a, b) with loop b inside loop a, as two int arrays (see `nest_loops`'s notes)."""
    n = len(loops)
    if n < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    lo = np.array([loop.min(axis=0) for loop in loops])
    hi = np.array([loop.max(axis=0) for loop in loops])
    # A little wider than each box: a crossing's x may round past the edge's end, so a point just
    # outside the box could still count as inside the loop.
    margin = 1e-9 * (hi - lo).max(axis=1, keepdims=True) + 1e-12 * np.maximum(np.abs(lo), np.abs(hi))
    tree = shapely.STRtree(shapely.box(*(lo - margin).T, *(hi + margin).T))
    probes = np.array([loop[0] for loop in loops])
    inner, outer = tree.query(shapely.points(probes))
    mine = outer != inner
    inner, outer = inner[mine].astype(np.int64), outer[mine].astype(np.int64)
    by_outer = np.argsort(outer, kind="stable")
    bounds = np.searchsorted(outer[by_outer], np.arange(n + 1))
    inside = np.zeros(len(inner), dtype=bool)
    for a, pairs in _by_loop(loops, by_outer, bounds, np.ones(len(inner), dtype=bool)):
        inside[pairs] = inside_loops(probes[inner[pairs]], [loops[a]])
    # The test is rounding where the point lies on the other loop: judged again off it where that
    # made the loop outside (two outlines would overlap) ...
    unsure = np.zeros(len(inner), dtype=bool)
    for a, pairs in _by_loop(loops, by_outer, bounds, ~inside):
        unsure[pairs] = distance_to_loops(probes[inner[pairs]], [loops[a]]) <= _touch_tolerance(loops[a])
    for j in np.flatnonzero(unsure):
        inside[j] = _inside_off_boundary(loops[inner[j]], loops[outer[j]], outer[j] < inner[j])
    # ... or inside each other (no two loops can be).
    key = outer * n + inner
    mutual = inside & np.isin(inner * n + outer, key[inside])
    for j in np.flatnonzero(mutual):
        inside[j] = _inside_off_boundary(loops[inner[j]], loops[outer[j]], outer[j] < inner[j])
    return outer[inside], inner[inside]


def _by_loop(loops, by_outer, bounds, wanted):
    """(a, pair indices) for every loop a: its pairs that are `wanted`, a chunk at a time.

    Chunks keep the (pairs, points of a) temporaries of `inside_loops` and
    `distance_to_loops` under about a million elements.
    """
    for a in range(len(loops)):
        pairs = by_outer[bounds[a]:bounds[a + 1]]
        pairs = pairs[wanted[pairs]]
        step = max(1, (1 << 20) // len(loops[a]))
        for k in range(0, len(pairs), step):
            yield a, pairs[k:k + step]


def _touch_tolerance(loop):
    """Nearer a loop than this is on it (rounding decides which side)."""
    return 1e-9 * float(np.ptp(loop, axis=0).max()) + 1e-12 * float(np.abs(loop).max())


def _inside_off_boundary(loop, other, drawn_over):
    """Whether `loop` lies inside `other`, judged at the first of its points and edge midpoints off `other`.

    `drawn_over` is the answer when every such point lies on `other` (one loop drawn over the other).
    """
    mid = 0.5 * (loop + np.roll(loop, -1, axis=0))
    points = np.empty((2 * len(loop), 2))
    points[0::2], points[1::2] = loop, mid
    tolerance = _touch_tolerance(other)
    step = max(1, (1 << 20) // len(other))
    for k in range(0, len(points), step):
        chunk = points[k:k + step]
        off = np.flatnonzero(distance_to_loops(chunk, [other]) > tolerance)
        if len(off):
            return bool(inside_loops(chunk[off[:1]], [other])[0])
    return drawn_over
