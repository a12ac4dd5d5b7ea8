"""Constrained Delaunay refinement by edge flips: insert Steiner points, then Lawson flips.

Boundary edges have one triangle only, so they are never flipped: the result is
a constrained Delaunay triangulation of whatever outline (holes included) the
starting triangulation covers. Everything is plain arithmetic in a fixed order,
so the same input gives the same triangles, bit for bit.

Point location (`FlipTriangulation.insert`) tests only the triangles whose
bounding box holds the point, and every near-flat one: a triangle that is not
near-flat cannot pass the containment test for a point outside its box (its
barycentric coordinates would be off by more than rounding), so this finds the
same triangle as testing them all, in time that grows with the mesh only
through four comparisons a triangle.
"""
from typing import Optional

import numpy as np

# The most in-circle tests `polygon_mesh` lets one `flip_to_delaunay` make: 5 times what a square of
# 10,000 vertices needs (about 20 a triangle); an outline many edges long and few wide needs hundreds a
# triangle (its flips grow with the square of its length in edges), and this many take about 10 s.
MAX_FLIP_TESTS = 2_000_000
# A triangle whose doubled area is under this times its longest edge squared is near-flat: its
# containment test is tried for every point (rounding could pass it anywhere), not only inside its box.
NEAR_FLAT = 1e-6


def _incircle(a, b, c, d):
    """Positive when d is inside the circle through the counter-clockwise a, b, c.

    Plain float arithmetic (a numpy call per test was 70% of the meshing time),
    in the same order as the 3x3 determinant it expands.
    """
    ax, ay = float(a[0]) - float(d[0]), float(a[1]) - float(d[1])
    bx, by = float(b[0]) - float(d[0]), float(b[1]) - float(d[1])
    cx, cy = float(c[0]) - float(d[0]), float(c[1]) - float(d[1])
    sa, sb, sc = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    return (ax * (by * sc - sb * cy)
            - ay * (bx * sc - sb * cx)
            + sa * (bx * cy - by * cx))


class FlipTriangulation:
    """A mutable triangle set with directed-edge lookup, for insertion and flips."""

    def __init__(self, points: np.ndarray, triangles: np.ndarray) -> None:
        self.p = points
        self.tris = [list(t) for t in triangles]
        self.edge = {}
        for k, _tri in enumerate(self.tris):
            self._register(k)
        # Point location's copy of the triangles, their boxes and near-flat marks (see `insert`); built on
        # the first insertion and dropped by anything else that changes the triangles.
        self._located = None
        # The boundary edges for `insert_on_boundary` (flips and interior splits leave them as they are).
        self._boundary = None

    def _register(self, k):
        a, b, c = self.tris[k]
        self.edge[(a, b)] = k
        self.edge[(b, c)] = k
        self.edge[(c, a)] = k

    def _unregister(self, k):
        a, b, c = self.tris[k]
        for e in ((a, b), (b, c), (c, a)):
            if self.edge.get(e) == k:
                del self.edge[e]

    def insert(self, index: int) -> bool:
        """Split the triangle that strictly contains point `index` into three.

        The first triangle (in index order) whose test passes, as if every
        triangle were tested: only those whose box holds the point, or that are
        near-flat, can pass.
        """
        q = self.p[index]
        if self._located is None:
            self._locate_all()
        rows, boxes, near_flat = self._located
        count = len(self.tris)
        box = boxes[:count]
        candidates = np.flatnonzero(((box[:, 0] <= q[0]) & (box[:, 1] <= q[1]) & (box[:, 2] >= q[0])
                                     & (box[:, 3] >= q[1])) | near_flat[:count])
        tri = rows[candidates]
        a, b, c = (self.p[tri[:, k]] for k in range(3))

        def side(u, v):
            return (v[:, 0] - u[:, 0]) * (q[1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (q[0] - u[:, 0])

        area2 = side(a, b) + side(b, c) + side(c, a)
        flat = np.abs(area2) < 1e-12
        s = np.stack([side(b, c), side(c, a), side(a, b)], axis=1) / np.where(flat, 1.0, area2)[:, None]
        inside = np.all(s > 1e-6, axis=1) & ~flat
        if not inside.any():
            return False
        k = int(candidates[np.flatnonzero(inside)[0]])
        a, b, c = self.tris[k]
        self._unregister(k)
        self.tris[k] = [a, b, index]
        self.tris.append([b, c, index])
        self.tris.append([c, a, index])
        for t in (k, len(self.tris) - 2, len(self.tris) - 1):
            self._register(t)
        self._located_update((k, len(self.tris) - 2, len(self.tris) - 1))
        return True

    def _locate_all(self):
        """Point location's arrays for every triangle, with room to grow."""
        count = len(self.tris)
        rows = np.zeros((max(2 * count, 16), 3), dtype=np.int64)
        self._located = (rows, np.zeros((len(rows), 4)), np.zeros(len(rows), dtype=bool))
        if count:
            rows[:count] = np.array(self.tris, dtype=np.int64)
            self._located_update(np.arange(count))

    def _located_update(self, changed):
        """Refresh point location's row, box and near-flat mark of the triangles `changed`."""
        rows, boxes, near_flat = self._located
        changed = np.asarray(changed, dtype=np.int64)
        if len(self.tris) > len(rows):
            grown = max(2 * len(rows), len(self.tris))
            rows = np.concatenate([rows, np.zeros((grown - len(rows), 3), dtype=np.int64)])
            boxes = np.concatenate([boxes, np.zeros((grown - len(boxes), 4))])
            near_flat = np.concatenate([near_flat, np.zeros(grown - len(near_flat), dtype=bool)])
            self._located = (rows, boxes, near_flat)
        rows[changed] = [self.tris[k] for k in changed]
        corners = self.p[rows[changed]]  # (k, 3, 2)
        boxes[changed, :2] = corners.min(axis=1)
        boxes[changed, 2:] = corners.max(axis=1)
        u = corners[:, 1] - corners[:, 0]
        v = corners[:, 2] - corners[:, 0]
        w = corners[:, 2] - corners[:, 1]
        area2 = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        longest2 = np.maximum(np.maximum((u * u).sum(1), (v * v).sum(1)), (w * w).sum(1))
        near_flat[changed] = ~(area2 >= NEAR_FLAT * longest2)

    def insert_on_boundary(self, index: int) -> bool:
        """Split the boundary edge that point `index` lies on (earcut leaves out collinear outline points).

        The first boundary edge (in the edge table's order) that the point lies
        on, as if every edge were tried: a vectorized test with some slack picks
        the few it could be, the exact test decides among them, and where two
        or more pass (a degenerate outline) every edge is tried in order.

        Returns
        -------
        inserted : bool
            False when the point is on no boundary edge.
        """
        q = self.p[index]
        if self._boundary is None:
            edges = [e for e in self.edge if (e[1], e[0]) not in self.edge]
            self._boundary = [np.array(edges, dtype=np.int64).reshape(-1, 2), len(edges)]
        edges, count = self._boundary
        pa, pb = self.p[edges[:count, 0]], self.p[edges[:count, 1]]
        ab = pb - pa
        length2 = (ab * ab).sum(1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((q - pa) * ab).sum(1) / length2
        off = np.abs(ab[:, 0] * (q[1] - pa[:, 1]) - ab[:, 1] * (q[0] - pa[:, 0]))
        near = np.flatnonzero((t > -1e-9) & (t < 1 + 1e-9) & (off <= 2e-9 * length2))
        on = [j for j in near if self._on_edge(q, *edges[j])]
        if len(on) > 1:
            on = [next(((a, b) for (a, b) in self.edge if (b, a) not in self.edge and self._on_edge(q, a, b)))]
            j = int(np.flatnonzero((edges[:count, 0] == on[0][0]) & (edges[:count, 1] == on[0][1]))[0])
        elif on:
            j = int(on[0])
        else:
            return False
        a, b = int(edges[j, 0]), int(edges[j, 1])
        k = self.edge[(a, b)]
        tri = self.tris[k]
        c = tri[(tri.index(b) + 1) % 3]
        self._located = None
        self._unregister(k)
        self.tris[k] = [a, index, c]
        self.tris.append([index, b, c])
        self._register(k)
        self._register(len(self.tris) - 1)
        # The boundary edge a -> b is now a -> index -> b (splits are the only changes to the boundary).
        if count == len(edges):
            edges = np.concatenate([edges, np.zeros((max(count, 16), 2), dtype=np.int64)])
        edges[j] = (a, index)
        edges[count] = (index, b)
        self._boundary = [edges, count + 1]
        return True

    def _on_edge(self, q, a, b):
        """Whether point q lies strictly inside the edge a -> b (the test `insert_on_boundary` applies)."""
        pa, pb = self.p[a], self.p[b]
        ab = pb - pa
        length2 = float(ab @ ab)
        t = float((q - pa) @ ab) / length2 if length2 > 0 else -1.0
        if not 0.0 < t < 1.0:
            return False
        off = abs(float(ab[0] * (q[1] - pa[1]) - ab[1] * (q[0] - pa[0])))
        return off <= 1e-9 * length2

    def flip_to_delaunay(self, max_tests: Optional[int] = None) -> bool:
        """Lawson flips until every interior edge is locally Delaunay.

        Parameters
        ----------
        max_tests : int, optional
            Stop after this many in-circle tests (see `MAX_FLIP_TESTS`).

        Returns
        -------
        done : bool
            False when it stopped at `max_tests` (still a triangulation, not yet Delaunay).
        """
        scale = float(np.ptp(self.p, axis=0).max()) ** 4
        stack = sorted(self.edge)
        tests = 0
        while stack:
            u, v = stack.pop()
            k = self.edge.get((u, v))
            m = self.edge.get((v, u))
            if k is None or m is None:
                continue
            if max_tests is not None and tests >= max_tests:
                return False
            tests += 1
            w, x = self._apexes(k, m, u, v)
            if _incircle(self.p[u], self.p[v], self.p[w], self.p[x]) <= 1e-12 * scale:
                continue
            self._flip(k, m, u, v)
            stack.extend([(u, x), (x, v), (v, w), (w, u)])
        return True

    def flip_degenerate(self) -> None:
        """Flip the long edge of every zero-area triangle (three collinear outline points from earcut).

        The long edge of such a triangle is interior, and the triangle beyond
        it has its apex strictly off the line, so the flip leaves two proper
        triangles.
        """
        scale = float(np.ptp(self.p, axis=0).max()) ** 2
        for k in range(len(self.tris)):
            a, b, c = self.tris[k]
            pa, pb, pc = self.p[a], self.p[b], self.p[c]
            area2 = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0])
            if abs(area2) > 1e-9 * scale:
                continue
            edges = [(a, b), (b, c), (c, a)]
            u, v = max(edges, key=lambda e: float(np.sum((self.p[e[0]] - self.p[e[1]]) ** 2)))
            m = self.edge.get((v, u))
            if m is None:
                continue
            self._flip(k, m, u, v)

    def _apexes(self, k, m, u, v):
        """The vertices opposite edge (u, v) in its two triangles k (u -> v) and m (v -> u)."""
        t, s = self.tris[k], self.tris[m]
        return t[(t.index(u) + 2) % 3], s[(s.index(v) + 2) % 3]

    def _flip(self, k, m, u, v):
        """Replace edge (u, v) shared by triangles k and m with the edge between their apexes."""
        w, x = self._apexes(k, m, u, v)
        self._located = None
        self._unregister(k)
        self._unregister(m)
        self.tris[k] = [u, x, w]
        self.tris[m] = [x, v, w]
        self._register(k)
        self._register(m)

    def array(self) -> np.ndarray:
        """(F, 3) int array, each row rotated to start at its smallest index, rows sorted."""
        tri = np.array(self.tris, dtype=np.int64)
        shift = np.argmin(tri, axis=1)
        tri = tri[np.arange(len(tri))[:, None], (shift[:, None] + np.arange(3)) % 3]
        return tri[np.lexsort((tri[:, 2], tri[:, 1], tri[:, 0]))]
