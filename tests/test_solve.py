"""The whole model (the paper's method with our choices, docs/paper-reproduction.md): key views exact,
properties, poses, options."""
import numpy as np
import pytest

from factory import copy_doc, disc_mesh, part_doc, two_view_doc
from toon25d.core import SolveOptions, euler_to_matrix, model_precompute, parse_model, triangle_signed_areas


def key_rotations(model, pose=0):
    return np.stack([v.rotation for v in model.poses[pose].views])


def random_doc(seed, n_parts=4, n_views=4):
    """A seeded random model: warped discs seen from random, distinct views."""
    rng = np.random.default_rng(seed)
    parts = [part_doc(f"p{i}", rng.normal(0, 3, 2), radius=rng.uniform(0.5, 1.5),
                      color=[float(c) for c in rng.uniform(0, 1, 4)], rings=2, segments=9,
                      depth_bias=float(rng.normal())) for i in range(n_parts)]
    angles = [(0.0, 0.0, 0.0)] + [tuple(rng.uniform([-180, -80, -30], [180, 80, 30])) for _ in range(n_views - 1)]
    views = []
    for j, (y, p, r) in enumerate(angles):
        entries = {}
        for part in parts:
            if j == 0:
                entries[part["name"]] = {}
                continue
            entries[part["name"]] = {
                "transform": {"translate": rng.normal(0, 1, 2).tolist(), "rotate": float(rng.uniform(-40, 40)),
                              "scale": rng.uniform(0.7, 1.3, 2).tolist()},
                "color": [float(c) for c in rng.uniform(0, 1, 4)],
            }
        views.append({"name": f"v{j}", "rotation": {"yaw": y, "pitch": p, "roll": r}, "parts": entries})
    return {"format": "toon25d/model", "version": 1, "name": f"random{seed}", "parts": parts, "views": views}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_key_views_come_back_exactly(seed):
    model = parse_model(random_doc(seed))
    sol = model_precompute(model).evaluate(key_rotations(model))
    for j, view in enumerate(model.key_views):
        np.testing.assert_array_equal(sol.weights[j], np.eye(len(model.key_views))[j])
        # 1e-9 model units: shapes of size ~3 through a Cholesky solve and a rotation.
        np.testing.assert_allclose(sol.anchors[j], view.anchors, atol=1e-9)
        np.testing.assert_allclose(sol.colors[j], view.colors, atol=1e-12)
        for i in range(len(model.parts)):
            np.testing.assert_allclose(sol.shapes[i][j], view.shapes[i], atol=1e-9)


def test_vectorized_evaluation_equals_one_view_at_a_time():
    model = parse_model(random_doc(3))
    solver = model_precompute(model, SolveOptions(chunk=7))  # several chunks, one ragged
    rng = np.random.default_rng(15)
    R = euler_to_matrix(*rng.uniform(-180, 180, (3, 30)))
    many = solver.evaluate(R)
    for n in (0, 6, 7, 29):
        one = solver.evaluate(R[n])
        np.testing.assert_allclose(one.anchors[0], many.anchors[n], atol=1e-12)
        np.testing.assert_allclose(one.depths[0], many.depths[n], atol=1e-12)
        for i in range(len(model.parts)):
            np.testing.assert_allclose(one.shapes[i][0], many.shapes[i][n], atol=1e-12)


def test_weights_sum_to_one_and_no_triangle_flips_on_random_views():
    model = parse_model(random_doc(4))
    rng = np.random.default_rng(16)
    sol = model_precompute(model).evaluate(euler_to_matrix(*rng.uniform(-180, 180, (3, 200))))
    np.testing.assert_allclose(sol.weights.sum(1), 1.0, atol=1e-12)
    for i, part in enumerate(model.parts):
        assert triangle_signed_areas(sol.shapes[i], part.triangles).min() > 0


def test_depth_is_anchor_depth_plus_bias_and_per_view_depth_blends():
    doc = two_view_doc()
    doc["parts"][1]["depth_bias"] = 0.25
    model = parse_model(doc)
    solver = model_precompute(model)
    R = euler_to_matrix(40.0, 10.0, 0.0)
    sol = solver.evaluate(R)
    v = solver.poses[0].anchors_3d
    np.testing.assert_allclose(sol.depths[0], (R @ v.T)[2] + [0.0, 0.25], atol=1e-12)
    doc["views"][0]["parts"]["head"]["depth"] = 3.0
    doc["views"][1]["parts"]["head"]["depth"] = -1.0
    sol = model_precompute(parse_model(doc)).evaluate(R)
    np.testing.assert_allclose(sol.depths[0, 0], sol.weights[0] @ [3.0, -1.0], atol=1e-12)


def test_hidden_part_has_alpha_zero_in_that_view_and_fades_between():
    doc = two_view_doc()
    doc["views"][1]["parts"]["ear"]["hidden"] = True
    model = parse_model(doc)
    # Eq. (7) as written (SolveOptions visibility "fade"); the default cut is tests/test_no_ghosts.py's.
    sol = model_precompute(model, SolveOptions(visibility="fade")).evaluate(
        np.stack([key_rotations(model)[1], euler_to_matrix(45.0, 0, 0)]))
    assert sol.colors[0, 1, 3] == 0.0
    assert 0.0 < sol.colors[1, 1, 3] < 1.0


def ghost_doc():
    v, t = disc_mesh(3, 12, 1.0)
    body = v * [1.0, 1.4] + [0.0, 0.4]  # taller than wide, so roll is visible
    part = {"name": "body", "color": "#eeeeffff", "mesh": {"vertices": body.tolist(), "triangles": t.tolist()}}
    eye = part_doc("eye", (0.3, 1.0), radius=0.2, color="#000000ff")
    views = []
    for name, roll in (("front", 0.0), ("roll90", 90.0), ("roll180", 180.0)):
        rot = np.radians(roll)
        rz = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
        # The same drawing turned in the picture plane, with a squash so key views differ.
        squash = {"front": 1.0, "roll90": 0.9, "roll180": 1.1}[name]
        entries = {}
        for p in (part, eye):
            pts = np.array(p["mesh"]["vertices"]) * [1.0, squash]
            entries[p["name"]] = {} if roll == 0 else {"vertices": (pts @ rz.T).tolist()}
        views.append({"name": name, "rotation": {"yaw": 0, "pitch": 0, "roll": roll}, "parts": entries})
    return {"format": "toon25d/model", "version": 1, "name": "ghost", "parts": [part, eye], "views": views}


def test_roll_only_key_views_blend_without_flips():
    model = parse_model(ghost_doc())
    rolls = np.linspace(-180, 180, 73)
    sol = model_precompute(model).evaluate(euler_to_matrix(0.0, 0.0, rolls))
    rest_area = triangle_signed_areas(model.parts[0].vertices, model.parts[0].triangles).sum()
    for i, part in enumerate(model.parts):
        assert triangle_signed_areas(sol.shapes[i], part.triangles).min() > 0
    # No collapse through the 180-degree ambiguity: the area stays between the squashes' areas.
    areas = triangle_signed_areas(sol.shapes[0], model.parts[0].triangles).sum(1)
    assert areas.min() > 0.85 * rest_area and areas.max() < 1.15 * rest_area
    # Pure roll is exact: at roll 135 the shape is the roll-compensated blend turned by 135 degrees.
    k = int(np.argmin(np.abs(rolls - 135)))
    local = sol.local_shapes[0][k]
    rot = np.radians(135.0)
    rz = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
    np.testing.assert_allclose(sol.shapes[0][k], sol.anchors[k, 0] + local @ rz.T, atol=1e-12)


def walk_doc(loop=True):
    doc = two_view_doc()
    stride = copy_doc(doc["views"])
    for entry in stride[0]["parts"].values():
        entry["transform"] = {"translate": [0.0, 0.5]}
    stride[1]["parts"]["head"] = {"transform": {"translate": [0.0, 0.5], "scale": [0.8, 1.0]}}
    del doc["views"]
    doc["poses"] = [{"name": "contact", "time": 0.0, "views": two_view_doc()["views"]},
                    {"name": "passing", "time": 0.5, "views": stride}]
    doc["loop"] = loop
    return doc


def test_poses_blend_linearly_in_time_and_loop():
    model = parse_model(walk_doc())
    assert model.duration == pytest.approx(1.0)  # two poses 0.5 apart: the loop takes one more step
    solver = model_precompute(model)
    R = euler_to_matrix(30.0, 5.0, 0.0)
    a, b = solver.evaluate(R, time=0.0), solver.evaluate(R, time=0.5)
    mid = solver.evaluate(R, time=0.25)
    np.testing.assert_allclose(mid.anchors, 0.5 * (a.anchors + b.anchors), atol=1e-12)
    np.testing.assert_allclose(mid.shapes[0], 0.5 * (a.shapes[0] + b.shapes[0]), atol=1e-12)
    np.testing.assert_allclose(mid.weights.sum(1), 1.0)
    # Looping: 0.75 is halfway from the last pose back to the first; 1.0 is the first again.
    back = solver.evaluate(R, time=0.75)
    np.testing.assert_allclose(back.anchors, 0.5 * (a.anchors + b.anchors), atol=1e-12)
    np.testing.assert_allclose(solver.evaluate(R, time=1.0).anchors, a.anchors, atol=1e-12)
    # Without a loop time clamps.
    clamp = model_precompute(parse_model(walk_doc(loop=False)))
    np.testing.assert_allclose(clamp.evaluate(R, time=9.0).anchors, b.anchors, atol=1e-12)


def test_comparison_options_run_and_differ():
    model = parse_model(random_doc(5))
    R = euler_to_matrix(25.0, 15.0, 0.0)[None]
    base = model_precompute(model).evaluate(R)
    for opts in (SolveOptions(anchors="3d"), SolveOptions(anchors="2d"), SolveOptions(shapes="linear"),
                 SolveOptions(weights="koyama"), SolveOptions(weights="rivers"), SolveOptions(weights="rademacher")):
        other = model_precompute(model, opts).evaluate(R)
        moved = max(np.abs(other.anchors - base.anchors).max(), np.abs(other.shapes[0] - base.shapes[0]).max())
        assert moved > 1e-6, opts
    with pytest.raises(ValueError, match="weights must be one of"):
        SolveOptions(weights="nearest")


def test_a_swing_between_poses_follows_the_arc():
    """Between two poses the rigid turn blends on the circle and the turned-back shape linearly: a
    bar drawn turned by 90 degrees in the second pose is, half-way, the bar turned by 45 degrees
    (full length), not the chord between the two (shortened to cos 45 = 71%)."""
    bar = part_doc("bar", (0.0, 0.0), radius=1.0)
    v = np.array(bar["mesh"]["vertices"])
    bar["mesh"]["vertices"] = (v * [2.0, 0.25]).round(6).tolist()  # a long bar along x
    doc = {"format": "toon25d/model", "version": 1, "name": "swing", "parts": [bar],
           "poses": [{"name": "down", "time": 0.0, "views": [{"name": "front", "rotation": {"preset": "front"},
                                                               "parts": {"bar": {}}}]},
                     {"name": "up", "time": 1.0, "views": [{"name": "front", "rotation": {"preset": "front"},
                                                             "parts": {"bar": {"transform": {"rotate": 90}}}}]}]}
    model = parse_model(doc)
    solver = model_precompute(model)
    rest = solver.rest_shapes[0]
    sol = solver.evaluate(np.eye(3), time=0.5)
    a = np.radians(45.0)
    turned = rest @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T
    # The ARAP turn of an exactly rotated key shape is exact (1e-9); the shape keeps its length.
    np.testing.assert_allclose(sol.local_shapes[0][0], turned, atol=1e-9)
    assert sol.turns[0, 0] == pytest.approx(a)
    # A quarter of the way: the blend of the two turns' (cos, sin), as every player blends rotations
    # (atan2(0.25, 0.75) = 18.4 degrees: not uniform in angle, but the file plays exactly this).
    q = solver.evaluate(np.eye(3), time=0.25)
    assert q.turns[0, 0] == pytest.approx(np.arctan2(0.25, 0.75))
    assert np.linalg.norm(q.local_shapes[0][0], axis=1).max() == pytest.approx(np.linalg.norm(rest, axis=1).max())
