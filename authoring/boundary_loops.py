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


def nest_loops(loops):
    """Group closed polylines into outlines with their holes (even-odd nesting).

    Parameters
    ----------
    loops : list of (m_k, 2) arrays
        Closed polylines that do not cross one another.

    Returns
    -------
    polygons : list of (outline index, list of hole indices)
        In the order of the outlines' first appearance; holes in their order.
        A loop inside an even number of others is an outline, inside an odd
        number a hole of the innermost outline around it.
    """
    n = len(loops)
    probe = [np.asarray(loop, dtype=float)[:1] for loop in loops]
    contains = np.zeros((n, n), dtype=bool)  # contains[a, b]: loop b lies inside loop a
    for a in range(n):
        for b in range(n):
            if a != b:
                contains[a, b] = bool(inside_loops(probe[b], [np.asarray(loops[a], dtype=float)])[0])
    depth = contains.sum(axis=0)
    polygons = {}
    order = []
    for b in range(n):
        if depth[b] % 2 == 0:
            polygons[b] = []
            order.append(b)
    for b in range(n):
        if depth[b] % 2 == 1:
            # The innermost outline around it: the containing loop with the greatest depth.
            around = [a for a in range(n) if contains[a, b] and depth[a] % 2 == 0]
            if around:
                polygons[max(around, key=lambda a: depth[a])].append(b)
    return [(a, polygons[a]) for a in order]


def loop_is_ccw(points):
    """Whether a closed polyline runs counter-clockwise (y up)."""
    return polygon_area(np.asarray(points, dtype=float)) > 0
