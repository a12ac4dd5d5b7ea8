"""The sample models in samples/: they validate, solve everywhere without flipping, cover
the features they claim, span the paper's Table 1, regenerate byte for byte, and the
README's table of them is up to date."""
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from toon25d.core import euler_to_matrix, model_precompute, read_model, triangle_signed_areas

REPO = Path(__file__).resolve().parent.parent
SAMPLES = REPO / "samples"
PATHS = sorted(SAMPLES.glob("*.toon.json"))
NAMES = [p.name[: -len(".toon.json")] for p in PATHS]
LARGEST = "parade"
WITH_PUPILS = [n for n, p in zip(NAMES, PATHS) if "pupil_l" in {q["name"] for q in json.loads(p.read_text())["parts"]}]


def _load_table_module():
    """samples/_table.py, imported from its path (samples/ is not a package)."""
    spec = importlib.util.spec_from_file_location("samples_table", SAMPLES / "_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def random_rotations(n, seed):
    """(n, 3, 3) rotations uniform over SO(3): normalized Gaussian quaternions."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


@pytest.fixture(scope="module")
def models():
    return {name: read_model(path) for name, path in zip(NAMES, PATHS)}


@pytest.fixture(scope="module")
def solvers(models):
    return {name: model_precompute(m) for name, m in models.items()}


def outline_vertices(triangles):
    """(k,) indices of the vertices on a mesh's outline (on an edge used by one triangle)."""
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    return np.unique(unique[count == 1])


def part_index(model, name):
    return [p.name for p in model.parts].index(name)


def key_view(model, name, pose=0):
    return next(v for v in model.poses[pose].views if v.name == name)


def test_at_least_six_samples_each_with_its_script():
    assert len(NAMES) >= 6, NAMES
    for name in NAMES:
        assert (SAMPLES / f"make_{name}.py").is_file(), name
    assert LARGEST in NAMES


@pytest.mark.parametrize("path", PATHS, ids=NAMES)
def test_sample_validates(path):
    model = read_model(path)  # raises ModelError with every problem
    assert model.name == path.name[: -len(".toon.json")]


@pytest.mark.parametrize("name", NAMES)
def test_200_random_views_are_finite_and_flip_nothing(models, solvers, name):
    model, solver = models[name], solvers[name]
    R = random_rotations(200, seed=2025)
    # Posed models: the 200 views spread over 8 random times of the cycle.
    times = np.random.default_rng(7).uniform(0.0, max(model.duration, 1e-9), 8) if model.posed else [0.0]
    chunks = np.array_split(np.arange(200), len(times))
    for time, index in zip(times, chunks):
        sol = solver.evaluate(R[index], time=float(time))
        for array in (sol.weights, sol.anchors, sol.depths, sol.colors):
            assert np.all(np.isfinite(array))
        assert np.allclose(sol.weights.sum(axis=1), 1.0)
        # Eq. (7) is a convex blend of colors in 0..1; weights sum to 1 only up
        # to round-off, so allow an ulp or two past the ends.
        assert np.all((sol.colors >= -1e-12) & (sol.colors <= 1 + 1e-12))
        for i, part in enumerate(model.parts):
            shapes = sol.shapes[i]
            assert np.all(np.isfinite(shapes)), part.name
            areas = triangle_signed_areas(shapes, part.triangles)
            # Strictly positive: a zero or negative signed area is a flipped or collapsed triangle.
            worst = np.unravel_index(np.argmin(areas), areas.shape)
            assert areas.min() > 0, f"{name}.{part.name}: triangle {worst[1]} flipped at t={time:.3f}, view {index[worst[0]]}"


@pytest.mark.parametrize("name", NAMES)
def test_key_views_come_back_exactly(models, solvers, name):
    model, solver = models[name], solvers[name]
    # The ARAP global step reproduces a key shape up to the linear solve's
    # round-off (dense Cholesky of a well-conditioned system: ~1e-10 of the
    # size); 1e-6 of the model height leaves room and is far below a pixel.
    tol = 1e-6 * model.height
    for pose in model.poses:
        sol = solver.evaluate(np.stack([v.rotation for v in pose.views]), time=pose.time)
        for j, view in enumerate(pose.views):
            for i, part in enumerate(model.parts):
                err = np.abs(sol.shapes[i][j] - view.shapes[i]).max()
                assert err < tol, f"{name}.{part.name} in {pose.name}/{view.name}: off by {err:.3g}"
            assert np.allclose(sol.colors[j], view.colors, atol=1e-12)


def test_sizes_span_the_papers_table_1(models):
    parts = {n: len(m.parts) for n, m in models.items()}
    key_views = {n: sum(len(p.views) for p in m.poses) for n, m in models.items()}
    per_pose = {n: len(m.poses[0].views) for n, m in models.items()}
    # Table 1: from the 6-part ghost to 26-27 parts, and from 2 to 8 key views.
    assert min(parts.values()) == 6 and max(parts.values()) == 27, parts
    assert min(per_pose.values()) == 2 and max(key_views.values()) == 8, key_views


def test_largest_sample_has_realistic_meshes(models):
    model = models[LARGEST]
    triangles = [len(p.triangles) for p in model.parts]
    assert len(model.parts) == 27 and sum(len(p.views) for p in model.poses) == 8
    assert all(100 <= t <= 400 for t in triangles), dict(zip([p.name for p in model.parts], triangles))
    assert 5000 <= sum(triangles) <= 10000, sum(triangles)
    for name, other in models.items():
        assert sum(len(p.triangles) for p in other.parts) <= sum(triangles), name


@pytest.mark.parametrize("path", PATHS, ids=NAMES)
def test_files_are_small_and_characters_a_few_hundred_units_tall(path):
    assert path.stat().st_size < 3 * 1024 * 1024
    # The brief's pixel-like units: a base-view height of roughly 200 to 400.
    assert 190 <= read_model(path).height <= 410


@pytest.mark.parametrize("name", NAMES)
def test_base_meshes_are_well_shaped(models, name):
    for part in models[name].parts:
        p = part.vertices[part.triangles]
        angles = []
        for k in range(3):
            u = p[:, (k + 1) % 3] - p[:, k]
            v = p[:, (k + 2) % 3] - p[:, k]
            cos = (u * v).sum(1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
            angles.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
        # Refined Delaunay meshes: no sliver under 15 degrees (slivers make
        # the per-triangle maps of eq. 5 ill-conditioned).
        assert np.min(angles) > 15.0, f"{name}.{part.name}: {np.min(angles):.1f} degrees"


# -- the features the samples are there to show --------------------------------

def test_mouse_ears_stay_round_discs_placed_where_no_3d_ear_would_be(models, solvers):
    model, solver = models["mouse"], solvers["mouse"]
    for ear in ("ear_l", "ear_r"):
        i = part_index(model, ear)
        base = model.parts[i].vertices - key_view(model, "front").anchors[i]
        for view in model.key_views:
            # The same drawing in every key view, only moved.
            assert np.abs(view.shapes[i] - view.anchors[i] - base).max() < 1e-3, (ear, view.name)
        # Eq. (2): no 3D point projects to every key view's placement; the
        # side views are several units off (the ears are 62 units wide).
        d = solver.poses[0].distortions[:, i]
        assert np.linalg.norm(d, axis=1).max() > 8.0, d
        # And in any view the solver draws a round disc: every outline point
        # at the same distance from the center (within 1%: ARAP round-off is far smaller).
        sol = solver.evaluate(random_rotations(50, seed=3))
        rim = sol.shapes[i][:, outline_vertices(model.parts[i].triangles)]
        radius = np.linalg.norm(rim - rim.mean(axis=1, keepdims=True), axis=2)
        assert np.abs(radius / radius.mean(axis=1, keepdims=True) - 1).max() < 0.01


def test_ghost_key_views_differ_only_by_roll(models, solvers):
    model = models["ghost"]
    views = model.key_views
    assert sorted(round(v.roll) for v in views) == [0, 90, 180]
    assert all(abs(v.yaw) < 1e-9 and abs(v.pitch) < 1e-9 for v in views)
    # Not merely the front turned: the skirt is redrawn in the roll views.
    body = part_index(model, "body")
    front = key_view(model, "front")
    rolled = key_view(model, "roll_90")
    turned = (front.shapes[body] - front.anchors[body]) @ euler_to_matrix(0, 0, 90)[:2, :2].T
    assert np.abs(rolled.shapes[body] - rolled.anchors[body] - turned).max() > 10.0


def test_some_sample_has_top_and_bottom_key_views(models):
    pitches = {n: sorted(round(v.pitch) for p in m.poses for v in p.views if abs(abs(v.pitch) - 90) < 1e-6)
               for n, m in models.items()}
    assert any(p == [-90, 90] for p in pitches.values()), pitches


def test_robot_walks_in_a_loop_of_two_poses_with_two_key_views_each(models, solvers):
    model, solver = models["robot"], solvers["robot"]
    assert model.posed and model.loop and len(model.poses) == 2
    assert [len(p.views) for p in model.poses] == [2, 2]
    leg = part_index(model, "leg_l")
    side = [key_view(model, "right", k).shapes[leg] for k in range(2)]
    assert np.abs(side[0] - side[1]).max() > 20.0  # the leg swings between the poses
    R = random_rotations(5, seed=11)
    a, b = solver.evaluate(R, time=0.1), solver.evaluate(R, time=0.1 + model.duration)
    assert np.allclose(a.anchors, b.anchors) and all(np.allclose(x, y) for x, y in zip(a.shapes, b.shapes))


def test_far_eye_is_hidden_in_side_views(models):
    checked = 0
    for model in models.values():
        names = [p.name for p in model.parts]
        for pose in model.poses:
            for view in pose.views:
                if abs(view.pitch) < 1e-9 and abs(abs(view.yaw) - 90) < 1e-9 and "eye_l" in names:
                    far = "eye_l" if view.yaw > 0 else "eye_r"  # yaw 90 shows the right side
                    assert view.hidden[names.index(far)], (model.name, view.name)
                    checked += 1
    assert checked >= 5


def test_cat_head_is_darker_from_behind(models, solvers):
    model = models["cat"]
    head = part_index(model, "head")
    front, back = key_view(model, "front").colors[head], key_view(model, "back").colors[head]

    def luma(c):
        return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]

    assert luma(back) < luma(front) - 0.05
    # Eq. (7) blends it in between.
    mid = solvers["cat"].evaluate(euler_to_matrix(135.0, 0.0, 0.0)[None]).colors[0, head]
    assert luma(back) < luma(mid) < luma(front)


def test_most_samples_have_pupils():
    assert len(WITH_PUPILS) >= 4, WITH_PUPILS


@pytest.mark.parametrize("name", WITH_PUPILS)
def test_pupils_stay_above_their_eyes(models, solvers, name):
    model = models[name]
    names = [p.name for p in model.parts]
    pairs = [(f"pupil_{s}", f"eye_{s}") for s in "lr"]
    sol = solvers[name].evaluate(random_rotations(200, seed=5))
    for pupil, eye in pairs:
        p, e = names.index(pupil), names.index(eye)
        assert model.parts[p].depth_bias > model.parts[e].depth_bias
        assert np.all(sol.depths[:, p] > sol.depths[:, e]), (pupil, eye)


def test_some_parts_have_a_given_anchor(models):
    found = []
    for path in PATHS:
        doc = json.loads(path.read_text())
        views = [v for p in doc.get("poses", [{"views": doc.get("views", [])}]) for v in p["views"]]
        for part in doc["parts"]:
            if all("anchor" in v["parts"][part["name"]] for v in views):
                found.append((doc["name"], part["name"]))
    assert ("cat", "tail") in found and ("parade", "plume") in found, found
    # The cat's tail anchor is its root, well away from the centroid of the curl.
    model = models["cat"]
    tail = part_index(model, "tail")
    front = key_view(model, "front")
    verts, tris = model.parts[tail].vertices, model.parts[tail].triangles
    a = triangle_signed_areas(verts, tris)
    centroid = (a[:, None] * verts[tris].mean(1)).sum(0) / a.sum()
    assert np.linalg.norm(front.anchors[tail] - centroid) > 20.0


# -- the generator and the README ----------------------------------------------

# The generators print every number rounded to samples/_rig.py's DECIMALS (4) places. The committed
# files were made on one Python stack; another BLAS may group the meshing and ARAP work differently
# and move a value that lies on a rounding edge by one unit of the last printed place, never more.
LAST_PLACE = 1e-4


def _sample_differences(made, kept, path="", out=None):
    """Where two sample documents differ beyond one unit of the last printed place (every string,
    integer and triangle index exactly)."""
    out = [] if out is None else out
    if isinstance(kept, dict) and isinstance(made, dict) and made.keys() == kept.keys():
        for key in kept:
            _sample_differences(made[key], kept[key], f"{path}.{key}", out)
    elif isinstance(kept, list) and isinstance(made, list) and len(made) == len(kept):
        for i, (a, b) in enumerate(zip(made, kept)):
            _sample_differences(a, b, f"{path}[{i}]", out)
    elif isinstance(kept, float) or isinstance(made, float):
        if type(made) not in (int, float) or not abs(made - kept) <= LAST_PLACE * (1 + 1e-9):
            out.append(f"{path}: {made!r}, committed {kept!r}")
    elif type(made) is not type(kept) or made != kept:
        out.append(f"{path}: {str(made)[:60]}, committed {str(kept)[:60]}")
    return out


def test_make_all_regenerates_every_file(tmp_path):
    """The committed files: the same bytes on the stack that made them (the lock); on another stack,
    a number on a rounding edge may move by one unit of its last place, and nothing else may change."""
    result = subprocess.run([sys.executable, str(SAMPLES / "make_all.py"), "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    made = sorted(p.name for p in tmp_path.iterdir())
    assert made == sorted(p.name for p in PATHS)
    for path in PATHS:
        if (tmp_path / path.name).read_bytes() != path.read_bytes():
            diffs = _sample_differences(json.loads((tmp_path / path.name).read_text()), json.loads(path.read_text()))
            assert not diffs, f"{path.name}: " + "; ".join(diffs[:10])


def test_the_sample_comparison_allows_only_the_last_place():
    kept = {"name": "cat", "parts": [{"triangles": [[0, 1, 2]], "vertices": [[1.0, 2.5]]}]}
    assert _sample_differences(json.loads(json.dumps(kept)), kept) == []
    near = json.loads(json.dumps(kept))
    near["parts"][0]["vertices"][0][1] = 2.5001
    assert _sample_differences(near, kept) == []
    far = json.loads(json.dumps(kept))
    far["parts"][0]["vertices"][0][1] = 2.5003
    assert _sample_differences(far, kept) == [".parts[0].vertices[0][1]: 2.5003, committed 2.5"]
    other = json.loads(json.dumps(kept))
    other["parts"][0]["triangles"][0][2] = 3
    assert len(_sample_differences(other, kept)) == 1


def test_readme_table_matches_the_files():
    table = _load_table_module()
    current = table.readme_current_block(REPO / "README.md")
    assert current is not None, "README.md lacks the samples markers"
    assert current == table.readme_block().strip("\n"), "run: .venv/bin/python samples/make_all.py --readme"
    rows = [line for line in table.samples_table().splitlines()[2:]]
    assert len(rows) == len(NAMES)
    for name in NAMES:
        stats = table.sample_stats(SAMPLES / f"{name}.toon.json")
        model = read_model(SAMPLES / f"{name}.toon.json")
        assert stats["parts"] == len(model.parts)
        assert stats["key_views"] == sum(len(p.views) for p in model.poses)
        assert stats["triangles"] == sum(len(p.triangles) for p in model.parts)
        assert any(f"`{name}`" in row and f"{stats['triangles']:,}" in row for row in rows), name
        assert (REPO / "docs" / "sheets" / f"{name}.png").is_file(), name


def test_samples_readme_describes_every_sample():
    text = (SAMPLES / "README.md").read_text()
    for name in NAMES:
        assert f"`{name}`" in text, name
