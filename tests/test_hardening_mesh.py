"""The mesher's bounds: hostile drawings get a located one-line error, or bounded work, never a crash or a hang
(issue 23, "hardening").

Each command-line test is one finding of the adversarial battery, run for real: ``toon25d import`` in a
subprocess under a 2 GiB address-space limit and a timeout (a failure detector, not a timing bar). It must
exit 1 (2 for a bad argument) with the problem on one located line (file, line, view, part), no traceback
and no output file. The unit tests check the estimate that refuses a mesh before anything is allocated
(`polygon_mesh.estimate_mesh_vertices`) against analytic counts, and that the bounded hexagonal grid,
point location and loop nesting give exactly what the exhaustive versions give.
"""
import math
import re
import resource
import subprocess
import sys
import time
import tracemalloc

import numpy as np
import pytest

from toon25d.authoring import MeshingError, outline_mesh, polygon_mesh
from toon25d.authoring import delaunay_refine
from toon25d.authoring.boundary_loops import MAX_LOOPS, LoopLimitError, nest_loops
from toon25d.authoring.export_svg import export_svg
from toon25d.authoring.match_outline import best_cyclic_shift
from toon25d.authoring.outline_geometry import distance_to_loops, inside_loops, polygon_area
from toon25d.core import read_model

mesher = sys.modules["toon25d.authoring.polygon_mesh"]  # the module (the package exports its function)
MAX_MESH_VERTICES = mesher.MAX_MESH_VERTICES

TOON25D = [sys.executable, "-m", "toon25d"]
QUICK = 20  # seconds: a run past this is a hang
CHILD_MEMORY = 2 << 30


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (CHILD_MEMORY, CHILD_MEMORY))


def svg(body):
    """A one-view drawing (layer 'front') of `body`, 400 x 400 user units."""
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            'width="400" height="400" viewBox="0 0 400 400">'
            f'<g inkscape:groupmode="layer" id="Lfront" inkscape:label="front">{body}</g></svg>')


def square(x, y, side):
    return f"M {x},{y} h {side} v {side} h {-side} Z "


def part(name, d, style="fill:#3366cc", extra=""):
    return f'<path inkscape:label="{name}" id="{name}" style="{style}" d="{d}" {extra}/>'


def run_import(tmp_path, text, *args, name="hostile.svg", timeout=QUICK):
    """`toon25d import` of a drawing as a user would run it: (CompletedProcess, drawing path, output path)."""
    drawing = tmp_path / name
    drawing.write_text(text)
    output = tmp_path / "out.toon.json"
    done = subprocess.run(TOON25D + ["import", str(drawing), "-o", str(output), *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, preexec_fn=_limit_memory)
    return done, drawing, output


def refused(done, output, prefix, *fragments, status=1):
    """The located line starting with `prefix` and holding every fragment; exit `status`, no traceback or output."""
    out = done.stdout + done.stderr
    assert "Traceback" not in out and "Error:" not in out, out[-3000:]
    assert done.returncode == status, (done.returncode, out[-3000:])
    assert not output.exists()
    lines = [line for line in done.stderr.splitlines() if line.startswith(prefix)]
    assert len(lines) == 1, done.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


# -- the command line: findings ---------------------------------------------------------------------

def test_a_sliver_skewed_to_a_near_right_angle_is_refused_before_its_grid(tmp_path):
    """Was: MemoryError (the hexagonal grid of the sliver's bounding box asked for 4.99 GiB). Refused on its
    estimate (34 million vertices, most on its 115-million-unit-long sides), by the mesher or, first, by the
    import's limit for the whole model (which sums the same estimates)."""
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200),
                                                          extra='transform="skewX(89.9999)"')))
    refused(done, output, f"{drawing}:1: view 'front' > part 'body': ", "vertices", "over the limit of", "--edge")
    assert done.stderr.splitlines()[-1] == f"toon25d import: 1 problem in {drawing}; nothing written"


@pytest.mark.parametrize("edge", ["0.01", "1e-300"])
def test_a_tiny_edge_is_refused_on_its_estimate(tmp_path, edge):
    """Was: MemoryError (2.24 GiB for --edge 0.01) and "Maximum allowed size exceeded" (--edge 1e-300)."""
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200))), "--edge", edge)
    refused(done, output, f"{drawing}:1: view 'front' > part 'body': ", "vertices", "over the limit of", "--edge")


def test_a_mesh_over_the_mesher_limit_names_the_estimate_and_an_edge_that_fits(tmp_path):
    # About 12,000 vertices: within the import's limit for the whole model, over the mesher's for one mesh.
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200))), "--edge", 2)
    line = refused(done, output, f"{drawing}:1: view 'front' > part 'body': cannot mesh the outline: ",
                   "at edge length 2 this outline (200 x 200) would make a mesh of about 11,951 vertices, "
                   f"over the limit of {MAX_MESH_VERTICES:,} (hint: a longer edge length: --edge 2.2 or more)")
    suggested = float(re.search(r"--edge (\S+) or more", line).group(1))
    corners = [np.ones(4, dtype=bool)]
    assert mesher.estimate_mesh_vertices([square_loop(200.0)], suggested, corners) <= MAX_MESH_VERTICES


def test_a_long_thin_bar_with_a_hole_is_refused_after_bounded_work(tmp_path):
    """Was: 30 s, and minutes for longer bars within the vertex limit (every point earcut left off the
    bar's straight sides looked for its edge among all edges; the slivers across the bar take millions of
    flips). Now the points find their edges at once, and the flips stop at `MAX_FLIP_TESTS` (2,000,000,
    some 10 s): lowered here to 100,000 to keep the test quick, through the command line's own `main`."""
    d = "M 10,100 h 700 v 4 h -700 Z M 360,101.2 v 1.6 h 1.6 v -1.6 Z"
    drawing, output = tmp_path / "bar.svg", tmp_path / "out.toon.json"
    drawing.write_text(svg(part("bar", d)))
    code = ("import sys; import toon25d.authoring; "
            "sys.modules['toon25d.authoring.polygon_mesh'].MAX_FLIP_TESTS = 100_000; "
            "from toon25d.cli.main import main; sys.exit(main(sys.argv[1:]))")
    done = subprocess.run([sys.executable, "-c", code, "import", str(drawing), "-o", str(output), "--edge", "1"],
                          capture_output=True, text=True, timeout=QUICK, preexec_fn=_limit_memory)
    refused(done, output, f"{drawing}:1: view 'front' > part 'bar': cannot mesh the outline: ",
            "at edge length 1 the outline is too long and thin to mesh", "more than 100,000 flip tests",
            "(hint: a longer edge length")


@pytest.mark.parametrize("edge", ["nan", "1e400", "-0", "-1", "abc"])
def test_an_edge_that_is_no_length_is_an_argument_error(tmp_path, edge):
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200))), f"--edge={edge}")
    refused(done, output, "toon25d import: error: argument --edge: expected a", status=2)


def test_a_tiny_part_beside_a_big_one_is_meshed(tmp_path):
    """Was: "Maximum allowed size exceeded", then a refusal with a 10^300-vertex estimate: the speck's
    area, taken about the origin, cancelled to nothing and so did its default edge. About its own
    first point the area is the speck's, and so is the edge."""
    done, drawing, output = run_import(tmp_path, svg(part("body", square(0, 0, 400))
                                                     + part("speck", square(10, 10, 1e-9), "fill:#111111")))
    assert done.returncode == 0, done.stderr
    assert [p.name for p in read_model(str(output)).parts] == ["body", "speck"]


def test_a_square_drawn_twice_under_evenodd_fills_nothing_and_is_refused(tmp_path):
    """Was: accepted as a mesh (two copies of the square, one over the other); even-odd fills nothing there."""
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200) * 2,
                                                          "fill:#3366cc;fill-rule:evenodd")))
    refused(done, output, f"{drawing}:1: view 'front' > part 'body': ", "fills nothing")


def test_a_square_drawn_twice_the_other_way_under_nonzero_is_refused(tmp_path):
    """Was: accepted as two meshes over each other; windings +1 and -1 fill nothing."""
    back = "M 100,100 v 200 h 200 v -200 Z"
    done, drawing, output = run_import(tmp_path, svg(part("body", square(100, 100, 200) + back)))
    refused(done, output, f"{drawing}:1: view 'front' > part 'body': ", "fills nothing")


def test_a_square_drawn_twice_the_same_way_under_nonzero_is_the_square(tmp_path):
    """Was: two meshes over each other (twice the triangles); winding 2 fills the square once."""
    once, _, _ = run_import(tmp_path, svg(part("body", square(100, 100, 200))), "--edge", 20, name="once.svg")
    twice, _, _ = run_import(tmp_path, svg(part("body", square(100, 100, 200) * 2)), "--edge", 20, name="twice.svg")
    assert once.returncode == 0 and twice.returncode == 0, once.stderr + twice.stderr
    count = re.compile(r"(\d+) triangles")
    assert count.search(twice.stdout).group(1) == count.search(once.stdout).group(1)


@pytest.mark.parametrize("copy", ["same", "rotated"])
def test_a_kept_mesh_with_a_repeated_triangle_is_refused(tmp_path, copy):
    """Was: accepted (the model reader now refuses repeated triangles; the import reports it at the base
    view's element, with its line, and says to delete the stale kept mesh)."""
    text = export_svg(read_model("samples/ghost.toon.json")).decode()
    mesh = re.search(r'data-toon25d-mesh="[^";]*;([^"]*)"', text)
    triangles = mesh.group(1).split()
    a, b, c = triangles[0].split(",")
    extra = triangles[0] if copy == "same" else f"{b},{c},{a}"
    text = text[:mesh.start(1)] + " ".join(triangles + [extra]) + text[mesh.end(1):]
    done, drawing, output = run_import(tmp_path, text)
    line = text[:text.index('data-toon25d-mesh=')].count("\n") + 1  # the kept mesh's element
    refused(done, output, f"{drawing}:", f"view 'front' > part 'body': mesh.triangles[{len(triangles)}]: the same "
                                         "triangle as triangles[0]", "delete the attribute")
    assert re.search(rf"^{re.escape(str(drawing))}:(\d+): ", done.stderr, re.M).group(1) == str(line)


def test_100000_subpaths_are_refused_within_seconds(tmp_path):
    """Was: MemoryError (a 9.31 GiB all-pairs containment matrix in `nest_loops`)."""
    d = "".join(square(1 + (k % 300) * 1.3, 1 + (k // 300) * 1.1, 0.5) for k in range(100_000))
    done, drawing, output = run_import(tmp_path, svg(part("body", d)))
    refused(done, output, f"{drawing}:1: ")


# -- the estimate ---------------------------------------------------------------------------------------

CELL = math.sqrt(3) / 2


def square_loop(side, offset=(0.0, 0.0)):
    return np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]]) + offset


def test_the_estimate_of_a_square_is_its_boundary_and_its_hexagonal_cells():
    side, edge = 100.0, 100.0 / 30
    corners = [np.ones(4, dtype=bool)]
    estimate = mesher.estimate_mesh_vertices([square_loop(side)], edge, corners)
    assert estimate == pytest.approx(4 * side / edge + 4 + side * side / (edge * edge * CELL), rel=1e-12)
    # Far from the origin the same (the area is taken about the first point, not cancelled to noise).
    far = mesher.estimate_mesh_vertices([square_loop(side, (1e9, -1e9))], edge, corners)
    assert far == pytest.approx(estimate, rel=1e-6)
    # A hole takes its area off and adds its boundary.
    hole = square_loop(side / 2, (side / 4, side / 4))[::-1]
    with_hole = mesher.estimate_mesh_vertices([square_loop(side), hole], edge, corners * 2)
    assert with_hole == pytest.approx(estimate + 2 * side / edge + 4 - 0.25 * side * side / (edge * edge * CELL))


@pytest.mark.parametrize("shape, edge", [("square", 100.0 / 30), ("square", 5.0), ("small square", 5.0),
                                         ("circle", 3.0), ("ring", 2.5)])
def test_the_estimate_bounds_the_mesh_within_what_it_claims(shape, edge):
    """An upper bound, above the count by at most 1.2 L / h (the grid points kept off the loops)."""
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    circle = np.stack([50 * np.cos(t), 50 * np.sin(t)], axis=1)
    loops, nodes = {"square": ([square_loop(100.0)], [np.ones(4, dtype=bool)]),
                    "small square": ([square_loop(40.0)], [np.ones(4, dtype=bool)]),
                    "circle": ([circle], None),
                    "ring": ([circle, 0.4 * circle[::-1] + 5.0], None)}[shape]
    length = sum(float(np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1).sum()) for p in loops)
    estimate = mesher.estimate_mesh_vertices(loops, edge, nodes)
    count = len(outline_mesh(loops, edge, nodes=nodes).vertices)
    assert count <= estimate <= count + 1.2 * length / edge


def test_the_estimate_of_a_skewed_sliver_is_its_boundary_and_costs_nothing():
    skew = np.array([[1.0, math.tan(math.radians(89.9999))], [0.0, 1.0]])
    sliver = square_loop(200.0) @ skew.T
    length = float(np.linalg.norm(np.diff(np.vstack([sliver, sliver[:1]]), axis=0), axis=1).sum())
    corners = [np.ones(4, dtype=bool)]
    tracemalloc.start()
    try:
        estimate = mesher.estimate_mesh_vertices([sliver], 6.67, corners)
        with pytest.raises(MeshingError, match=f"over the limit of {MAX_MESH_VERTICES:,}"):
            outline_mesh([sliver], 6.67, nodes=corners)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert estimate == pytest.approx(length / 6.67 + 4 + 200.0 * 200.0 / (6.67 ** 2 * CELL), rel=1e-6)
    assert peak < 1 << 20


def test_the_suggested_edge_length_fits_and_is_near_the_shortest():
    loops, corners = [square_loop(200.0)], [np.ones(4, dtype=bool)]
    fits = mesher.shortest_edge_length(loops, corners)
    assert mesher.estimate_mesh_vertices(loops, fits, corners) <= MAX_MESH_VERTICES
    assert mesher.estimate_mesh_vertices(loops, 0.99 * fits, corners) > 0.97 * MAX_MESH_VERTICES
    # Nodes alone over the limit: no edge length helps.
    many = np.stack([np.cos(np.linspace(0, 2 * np.pi, MAX_MESH_VERTICES + 1, endpoint=False)),
                     np.sin(np.linspace(0, 2 * np.pi, MAX_MESH_VERTICES + 1, endpoint=False))], axis=1)
    every = [np.ones(len(many), dtype=bool)]
    assert mesher.shortest_edge_length([many], every) is None
    with pytest.raises(MeshingError, match="nodes alone are too many: simplify the path"):
        outline_mesh([many], 1.0, nodes=every)


def test_polygon_mesh_bounds_its_triangle_count():
    circle = np.stack([np.cos(np.linspace(0, 2 * np.pi, 64, endpoint=False)),
                       np.sin(np.linspace(0, 2 * np.pi, 64, endpoint=False))], axis=1)
    for bad in (0, 2 * MAX_MESH_VERTICES + 1):
        with pytest.raises(MeshingError, match="triangle count"):
            polygon_mesh(circle, triangles=bad)


# -- the bounded grid, point location and nesting give what the exhaustive ones give -----------------

def exhaustive_hex_grid(boundaries, spacing):
    """The grid as it was laid before: every point of the outline's bounding box, then tested."""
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


def star(points, radius, center=(0.0, 0.0), seed=0):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, points))
    r = radius * rng.uniform(0.3, 1.0, points)
    return np.stack([center[0] + r * np.cos(t), center[1] + r * np.sin(t)], axis=1)


@pytest.mark.parametrize("seed", range(6))
def test_the_hex_grid_is_the_exhaustive_one_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-3, 3)
    offset = rng.uniform(-1, 1, 2) * 10.0 ** rng.uniform(0, 5)
    loops = [offset + scale * star(int(rng.integers(5, 60)), 1.0, seed=seed)]
    if seed % 2:
        loops.append(offset + scale * star(12, 0.15, seed=seed + 100)[::-1])
    spacing = scale * rng.uniform(0.01, 0.2)
    assert np.array_equal(mesher._hex_grid(loops, spacing), exhaustive_hex_grid(loops, spacing))


def test_the_hex_grid_of_a_long_diagonal_sliver_follows_its_area_not_its_box():
    # 20,000 edges long and one wide: its bounding box holds 2e8 grid points, the sliver about 20,000.
    end = 20_000.0 / math.sqrt(2)
    sliver = np.array([[0.0, 0.0], [end, end], [end - 1.0, end + 1.0], [-1.0, 1.0]])
    tracemalloc.start()
    try:
        pts = mesher._hex_grid([sliver], 1.0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert 0 < len(pts) < 2 * 20_000 * math.sqrt(2) / CELL
    assert peak < 64 << 20
    assert np.all(inside_loops(pts, [sliver]))


class ExhaustiveLocation(delaunay_refine.FlipTriangulation):
    """Point location as it was: every triangle tested."""

    def insert(self, index):
        q = self.p[index]
        tri = np.array(self.tris)
        a, b, c = (self.p[tri[:, k]] for k in range(3))

        def side(u, v):
            return (v[:, 0] - u[:, 0]) * (q[1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (q[0] - u[:, 0])

        area2 = side(a, b) + side(b, c) + side(c, a)
        flat = np.abs(area2) < 1e-12
        s = np.stack([side(b, c), side(c, a), side(a, b)], axis=1) / np.where(flat, 1.0, area2)[:, None]
        inside = np.all(s > 1e-6, axis=1) & ~flat
        if not inside.any():
            return False
        k = int(np.flatnonzero(inside)[0])
        a, b, c = self.tris[k]
        self._unregister(k)
        self.tris[k] = [a, b, index]
        self.tris.append([b, c, index])
        self.tris.append([c, a, index])
        for t in (k, len(self.tris) - 2, len(self.tris) - 1):
            self._register(t)
        return True


@pytest.mark.parametrize("seed", range(4))
def test_point_location_finds_what_testing_every_triangle_finds(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    loops = [star(int(rng.integers(6, 40)), 50.0, seed=seed)]
    marks = [rng.random(len(loops[0])) < 0.5]
    if seed % 2:
        loops.append(star(10, 8.0, seed=seed + 7)[::-1])
        marks.append(np.zeros(10, dtype=bool))
    edge = float(rng.uniform(2.0, 6.0))
    fast = outline_mesh(loops, edge, nodes=marks)
    monkeypatch.setattr(mesher, "FlipTriangulation", ExhaustiveLocation)
    slow = outline_mesh(loops, edge, nodes=marks)
    assert np.array_equal(fast.vertices, slow.vertices) and np.array_equal(fast.triangles, slow.triangles)


class ExhaustiveBoundary(delaunay_refine.FlipTriangulation):
    """Boundary insertion as it was: every edge tried, in the edge table's order."""

    def insert_on_boundary(self, index):
        q = self.p[index]
        for (a, b), k in list(self.edge.items()):
            if (b, a) in self.edge:
                continue
            pa, pb = self.p[a], self.p[b]
            ab = pb - pa
            length2 = float(ab @ ab)
            t = float((q - pa) @ ab) / length2 if length2 > 0 else -1.0
            if not 0.0 < t < 1.0:
                continue
            if abs(float(ab[0] * (q[1] - pa[1]) - ab[1] * (q[0] - pa[0]))) > 1e-9 * length2:
                continue
            tri = self.tris[k]
            c = tri[(tri.index(b) + 1) % 3]
            self._located = None
            self._unregister(k)
            self.tris[k] = [a, index, c]
            self.tris.append([index, b, c])
            self._register(k)
            self._register(len(self.tris) - 1)
            return True
        return False


@pytest.mark.parametrize("seed", range(4))
def test_boundary_insertion_finds_what_trying_every_edge_finds(monkeypatch, seed):
    # Straight sides with holes: earcut leaves out the sides' points, which go back on their edges.
    rng = np.random.default_rng(seed)
    width, height = rng.uniform(20, 80, 2)
    outline = np.array([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]])
    side = rng.uniform(2, 0.3 * min(width, height))
    hole = square_loop(side, rng.uniform(0.2, 0.8, 2) * (width - side, height - side))[::-1]
    loops = [outline, hole]
    corners = [np.ones(4, dtype=bool)] * len(loops)
    edge = float(rng.uniform(1.5, 4.0))
    fast = outline_mesh(loops, edge, nodes=corners)
    monkeypatch.setattr(mesher, "FlipTriangulation", ExhaustiveBoundary)
    slow = outline_mesh(loops, edge, nodes=corners)
    assert np.array_equal(fast.vertices, slow.vertices) and np.array_equal(fast.triangles, slow.triangles)


def test_the_flip_budget_stops_flipping_and_says_so():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.45]])
    stopped = delaunay_refine.FlipTriangulation(points, [[0, 1, 2], [0, 2, 3]])
    stopped.insert(4)
    assert stopped.flip_to_delaunay(max_tests=1) is False
    done = delaunay_refine.FlipTriangulation(points, [[0, 1, 2], [0, 2, 3]])
    done.insert(4)
    assert done.flip_to_delaunay() is True


def test_the_best_cyclic_shift_of_a_long_loop_is_the_same_in_bounded_memory(monkeypatch):
    t = np.linspace(0, 2 * np.pi, 10_000, endpoint=False)
    mesh_loop = np.stack([np.cos(t), 0.6 * np.sin(t)], axis=1)
    s = np.linspace(0, 2 * np.pi, 5_000, endpoint=False) + 0.3
    drawn = np.stack([np.cos(s), 0.6 * np.sin(s)], axis=1)
    u = t / (2 * np.pi)
    tracemalloc.start()
    try:
        shift = best_cyclic_shift(mesh_loop, drawn, u)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 32 << 20  # all 360 shifts at once: about 140 MB
    monkeypatch.setattr(sys.modules["toon25d.authoring.match_outline"], "SHIFT_PAIRS_AT_ONCE", 1 << 40)
    assert best_cyclic_shift(mesh_loop, drawn, u) == shift


def exhaustive_nest(loops, rule):
    """`nest_loops` as it was: every pair tested at each loop's first point."""
    n = len(loops)
    sign = [1 if polygon_area(loop) > 0 else -1 for loop in loops]
    contains = np.zeros((n, n), dtype=bool)
    for a in range(n):
        for b in range(n):
            if a != b:
                contains[a, b] = bool(inside_loops(loops[b][:1], [loops[a]])[0])
    depth = contains.sum(axis=0)
    if rule == "evenodd":
        filled_in = depth % 2 == 0
        filled_out = ~filled_in
    else:
        around = np.array([sum(sign[a] for a in range(n) if contains[a, b]) for b in range(n)])
        filled_in = around + np.array(sign) != 0
        filled_out = around != 0
    outlines = [b for b in range(n) if filled_in[b] and not filled_out[b]]
    polygons = {b: [] for b in outlines}
    for b in range(n):
        if filled_out[b] and not filled_in[b]:
            around = [a for a in outlines if contains[a, b]]
            if around:
                polygons[max(around, key=lambda a: depth[a])].append(b)
    return [(a, polygons[a]) for a in outlines]


@pytest.mark.parametrize("seed", range(8))
def test_nesting_is_the_exhaustive_one_where_no_loop_touches_another(seed):
    rng = np.random.default_rng(seed)
    loops = []
    for _ in range(int(rng.integers(2, 30))):
        t = np.linspace(0, 2 * np.pi, int(rng.integers(3, 40)), endpoint=False)
        rx, ry = rng.uniform(0.5, 30, 2)
        loop = rng.uniform(-60, 60, 2) + np.stack([rx * np.cos(t), ry * np.sin(t)], axis=1)
        loops.append(loop if rng.random() < 0.5 else loop[::-1])
    for rule in ("evenodd", "nonzero"):
        assert nest_loops(loops, rule) == exhaustive_nest(loops, rule)


def test_a_loop_drawn_over_another_is_inside_the_first_drawn():
    sq = square_loop(1.0)
    turned = np.roll(sq, 2, axis=0)[::-1]  # the same square, from another corner, the other way
    assert nest_loops([sq, sq]) == [(0, [1])]  # an outline with itself for a hole: refused as touching
    assert nest_loops([sq, turned]) == [(0, [1])]
    assert nest_loops([sq, sq], "nonzero") == [(0, [])]  # winding 2: the square once
    assert nest_loops([sq, turned], "nonzero") == [(0, [1])]  # windings +1 -1: a hole that touches
    # A hole whose first point lies on the outline is still a hole (judged at a point off the outline).
    pinned = np.array([[0.0, 0.0], [0.2, 0.5], [0.5, 0.5], [0.5, 0.2]])
    assert nest_loops([sq, pinned]) == [(0, [1])]
    assert nest_loops([pinned, sq]) == [(1, [0])]
    # Two squares side by side that share a corner are two outlines.
    assert nest_loops([sq, square_loop(1.0, (1.0, 1.0))]) == [(0, []), (1, [])]


def test_nesting_is_bounded_and_refuses_more_loops_than_its_limit():
    sq = square_loop(0.5)
    side_by_side = [sq + (1.3 * (k % 40), 1.1 * (k // 40)) for k in range(MAX_LOOPS)]
    started = time.monotonic()
    assert nest_loops(side_by_side) == [(k, []) for k in range(MAX_LOOPS)]
    rings = [square_loop(k + 1.0, (-(k + 1.0) / 2, -(k + 1.0) / 2)) for k in range(MAX_LOOPS)]
    nested = nest_loops(rings)
    assert time.monotonic() - started < QUICK
    # Rings one inside the other, largest last: every other one is a hole of the one just around it.
    assert nested == [(k, [k - 1]) for k in range(1, MAX_LOOPS, 2)]
    with pytest.raises(LoopLimitError, match=f"{MAX_LOOPS + 1:,} subpaths .* over the limit of {MAX_LOOPS:,}"):
        nest_loops(side_by_side + [sq])
