"""The boundary loops of a triangle mesh, and their nesting into outlines and holes."""
import numpy as np

from .outline_geometry import inside_loops, polygon_area


def boundary_loops(triangles):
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


def nest_loops(loops, rule="evenodd"):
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
    """
    if rule not in ("evenodd", "nonzero"):
        raise ValueError(f"nest_loops: rule must be 'evenodd' or 'nonzero', got {rule!r}")
    n = len(loops)
    loops = [np.asarray(loop, dtype=float) for loop in loops]
    sign = [1 if polygon_area(loop) > 0 else -1 for loop in loops]
    probe = [loop[:1] for loop in loops]
    contains = np.zeros((n, n), dtype=bool)  # contains[a, b]: loop b lies inside loop a
    for a in range(n):
        for b in range(n):
            if a != b:
                contains[a, b] = bool(inside_loops(probe[b], [loops[a]])[0])
    depth = contains.sum(axis=0)
    if rule == "evenodd":
        filled_in = depth % 2 == 0  # the region just inside loop b
        filled_out = ~filled_in
    else:
        around = np.array([sum(sign[a] for a in range(n) if contains[a, b]) for b in range(n)])
        filled_in = around + np.array(sign) != 0
        filled_out = around != 0
    outlines = [b for b in range(n) if filled_in[b] and not filled_out[b]]
    polygons = {b: [] for b in outlines}
    for b in range(n):
        if filled_out[b] and not filled_in[b]:
            # A hole of the innermost outline around it.
            around = [a for a in outlines if contains[a, b]]
            if around:
                polygons[max(around, key=lambda a: depth[a])].append(b)
    return [(a, polygons[a]) for a in outlines]


def loop_is_ccw(points):
    """Whether a closed polyline runs counter-clockwise (y up)."""
    return polygon_area(np.asarray(points, dtype=float)) > 0
