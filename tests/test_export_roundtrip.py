"""Files read back through their format only (tests/reference_reader.py: glTF + the extension, no solver),
cell by cell against the exact solver: anchors, depth order, roll, vertices, colors, visibility.
"""
import os

import numpy as np
import pytest

from export_models import BUILT, SAMPLES, big_doc, export_doc, two_view_doc
from toon25d.core import euler_to_matrix, matrix_to_euler, model_precompute, read_model
from reference_reader import read_glb
from toon25d.exporter import BakeOptions, ExportOptions, GridOptions, MorphBasisOptions, export_model
from toon25d.file_format.srgb import linear_to_srgb
from toon25d.exporter.grid_refine import RefineOptions
from reference_reader import pose_shares

CASES = [("sample", p) for p in SAMPLES] + [("built", n) for n in BUILT]
IDS = [os.path.basename(p)[: -len(".toon.json")] if k == "sample" else p for k, p in CASES]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("roundtrip")
    out = {}
    for (kind, what), name in zip(CASES, IDS):
        if kind == "sample":
            glb = folder / f"{name}.glb"
            export_model(what, glb)
            out[name] = (read_glb(glb), read_model(what))
        else:
            glb, _ = export_doc(folder, BUILT[what](), name=name)
            out[name] = (read_glb(glb), read_model(str(glb)[: -4] + ".toon.json"))
    return out


def cell_rotations(f):
    """Every cell's rotation from the extension's axes and cell order alone."""
    angles = np.array([f.cell_angles(k) for k in range(f.cell_count)])
    return angles, euler_to_matrix(angles[:, 0], angles[:, 1], angles[:, 2])


def placed(f, pose, part):
    """(N, n, 2) vertices of a part at every cell, from the file: t + Rz(q) (rest + W T)."""
    p, d = f.parts[part], f.poses[pose]
    local = p.rest[None].astype(float) + np.einsum("nt,tvd->nvd", d.weights[part].astype(float), p.targets.astype(float))
    z, w = d.rotation[:, part, 2].astype(float), d.rotation[:, part, 3].astype(float)
    c, s = w * w - z * z, 2 * w * z
    x = c[:, None] * local[..., 0] - s[:, None] * local[..., 1]
    y = s[:, None] * local[..., 0] + c[:, None] * local[..., 1]
    return d.translation[:, part, None, :2].astype(float) + np.stack([x, y], axis=-1)


@pytest.mark.parametrize("name", IDS)
def test_cells_match_the_exact_solver(files, name):
    f, model = files[name]
    ext = f.extension
    scale, height = ext["modelScale"], ext["height"]
    angles, R = cell_rotations(f)
    solver = model_precompute(model)
    assert [p["name"] for p in ext["poses"]] == [p.name for p in solver.poses]
    offsets = np.cumsum([0] + [len(p.key_names) for p in solver.poses])
    worst = 0.0
    for pi, pose in enumerate(solver.poses):
        sol = solver.evaluate(R, time=pose.time)
        d = f.poses[pi]
        # Anchors (float32 of a unit-height model: 1e-6 of the height is ~10 float32 ulps).
        np.testing.assert_allclose(d.translation[..., :2], sol.anchors * scale, atol=1e-6 * height)
        # Rotation about +Z: the cell's roll plus each part's rigid turn (the mean angle of its ARAP
        # maps, core's `ViewSolution.turns`); the targets hold only what is left.
        turn = np.degrees(2 * np.arctan2(d.rotation[..., 2], d.rotation[..., 3]))
        diff = (turn - sol.rolls[:, None] - np.degrees(sol.turns) + 180) % 360 - 180
        assert np.abs(diff).max() < 1e-4  # degrees; float32 quaternions carry ~1e-5
        assert np.all(d.rotation[..., :2] == 0)
        # Every morph weight of every cell in [0, 1] (Blender and Unity clamp to it); the key
        # targets' weights are eq. 3's view weights of the cell (float32: 6e-8).
        for i, part in enumerate(f.parts):
            w = d.weights[i]
            assert w.min() >= 0.0 and w.max() <= 1.0, (name, part.name, w.min(), w.max())
            K = part.info["keyTargets"]
            np.testing.assert_allclose(w[:, :K], sol.weights, atol=1e-7)
        # Depth order: a part nearer than another (beyond ties) has a larger layer z.
        z, depth = d.translation[..., 2], sol.depths
        tie = 1e-6 * model.height
        nearer = depth[:, :, None] > depth[:, None, :] + tie
        assert np.all((z[:, :, None] > z[:, None, :])[nearer])
        # The slab: (P - 1) spacings of the affine map, plus at most (P - 1) least gaps of the push;
        # neighbours in a cell never closer than the least gap (float32 z: 1e-7 of slack).
        lay = ext["layering"]
        assert z.min() >= 0 and z.max() <= (len(model.parts) - 1) * (lay["spacing"] + lay["minGap"]) + 1e-7
        assert np.diff(np.sort(z, axis=1), axis=1).min() >= lay["minGap"] - 1e-7
        # Visibility: scale 0 exactly where alpha is at most hiddenAlpha.
        hidden = sol.colors[..., 3] <= ext["hiddenAlpha"]
        np.testing.assert_array_equal(d.scale[..., 0] == 0, hidden)
        np.testing.assert_array_equal(d.scale[~hidden], 1.0)
        # Colors: the table (sRGB, 16 bit: half a step is 7.6e-6) and the pointer channels (linear float32).
        np.testing.assert_allclose(d.colors, sol.colors, atol=8e-6)
        for i, lin in d.pointer_colors.items():
            np.testing.assert_allclose(linear_to_srgb(lin), sol.colors[:, i], atol=2e-5)
        for i, part in enumerate(f.parts):
            if i not in d.pointer_colors:  # a fixed color: the material's factor is the color everywhere
                np.testing.assert_allclose(np.broadcast_to(linear_to_srgb(part.base_color), sol.colors[:, i].shape),
                                           sol.colors[:, i], atol=2e-5)
        # View weights table: eq. (3) of this pose's key views.
        np.testing.assert_allclose(d.view_weights, sol.weights[:, offsets[pi]:offsets[pi + 1]], atol=1e-6)
        # Vertices: rest + weighted targets, rotated and placed, against the solver's shapes.
        for i in range(len(model.parts)):
            err = np.linalg.norm(placed(f, pi, i) - sol.shapes[i] * scale, axis=-1).max() / height
            worst = max(worst, err)
            # The file's own figure is an upper bound of what we measure (plus float32 rounding of it).
            assert err <= f.parts[i].info["fidelity"]["maxError"] * (1 + 1e-3) + 1e-7
    # The quality bar: every vertex of every cell within 0.1% of the model height.
    assert worst <= ext["fidelity"]["tolerance"]
    assert worst <= ext["fidelity"]["maxError"] * (1 + 1e-3) + 1e-7


@pytest.mark.parametrize("name", IDS)
def test_cell_lookup(files, name):
    """The cell order of the extension: cell k's angles map back to k, and nearest-cell lookup works."""
    f, _ = files[name]
    ax = f.extension["axes"]
    assert f.cell_count == ax["yaw"]["count"] * ax["pitch"]["count"] * ax["roll"]["count"]
    rng = np.random.default_rng(0)
    # Limited mode snaps to the coarse nodes only: on a refined axis ("values"), the cells at coarse nodes.
    iy, ip, ir = np.meshgrid(f.coarse_cells("yaw"), f.coarse_cells("pitch"), f.coarse_cells("roll"), indexing="ij")
    coarse = ((iy * ax["pitch"]["count"] + ip) * ax["roll"]["count"] + ir).ravel()
    for k in coarse[rng.integers(0, len(coarse), 50)]:  # (uniform: coarse is every cell, in order)
        yaw, pitch, roll = f.cell_angles(int(k))
        assert f.cell_index(yaw, pitch, roll) == k
        # Half a step off, towards the cell: still the same cell (limited mode rounds).
        step = ax["yaw"]["step"]
        assert f.cell_index(yaw + 0.4 * step, pitch, roll) == k
    # A cell at an extra node: limited mode reads the coarse cell within half a step.
    for k in sorted(set(range(f.cell_count)) - set(coarse.tolist()))[:50]:
        yaw, pitch, roll = f.cell_angles(k)
        got = f.cell_angles(f.cell_index(yaw, pitch, roll))
        assert all(abs(((g - a + 180.0) % 360.0) - 180.0) <= 0.5 * ax[n]["step"] + 1e-9
                   for g, a, n in zip(got, (yaw, pitch, roll), ("yaw", "pitch", "roll"))), (k, got)
    # Yaw wraps: -180 and 180 are the same cell.
    assert f.cell_index(-180.0, 0.0) == f.cell_index(180.0, 0.0)


def test_base_view_defaults(files):
    """Node defaults and mesh.weights show the base view in a static viewer."""
    f, model = files["twoview"]
    sol = model_precompute(model).evaluate(model.key_views[0].rotation)
    scale = f.extension["modelScale"]
    for i, part in enumerate(f.parts):
        node = f.gltf.nodes[part.node]
        np.testing.assert_allclose(node.translation[:2], sol.anchors[0, i] * scale, atol=1e-6)
        local = part.rest + np.tensordot(part.base_weights, part.targets, axes=1)
        q = np.array(node.rotation)
        a = 2 * np.arctan2(q[2], q[3])
        turned = local @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T
        np.testing.assert_allclose(turned, (sol.local_shapes[i][0]) * scale, atol=1e-5)
        assert 0.0 <= min(part.base_weights) and max(part.base_weights) <= 1.0


@pytest.mark.parametrize("name", ["ghostlike", "cat"])
def test_key_targets_are_key_shapes_minus_rest(files, name):
    """Target j of a part is its key shape in view j turned back by its own rigid turn, minus the rest
    shape (roll-compensated, anchor-relative); the mesh's POSITION is the rest shape plus the
    correctives' offset, which the base view's corrective weights undo."""
    f, model = files[name]
    solver = model_precompute(model)
    scale = f.extension["modelScale"]
    for i, part in enumerate(f.parts):
        keys = solver.key_shapes(i)
        turns = solver.key_turns(i)
        for j, kv in enumerate(f.extension["keyViews"]):
            c, s = np.cos(-turns[j]), np.sin(-turns[j])
            back = keys[j] @ np.array([[c, -s], [s, c]]).T
            np.testing.assert_allclose(part.targets[kv["target"]], (back - solver.rest_shapes[i]) * scale, atol=1e-6)
        K = len(f.extension["keyViews"])
        base = part.rest + np.tensordot(part.base_weights[K:], part.targets[K:], axes=1)
        np.testing.assert_allclose(base, solver.rest_shapes[i] * scale, atol=1e-6)


def test_roll_axis(files):
    """Roll key views bake a 36-step roll axis (rollMode baked); others hold roll at 0 (inPlane)."""
    f, _ = files["ghostlike"]
    assert f.extension["rollMode"] == "baked"
    assert f.extension["axes"]["roll"] == {"start": -180.0, "step": 10.0, "count": 36, "wrap": True}
    assert f.cell_count == 36 * 19 * 36
    g, _ = files["twoview"]
    assert g.extension["rollMode"] == "inPlane"
    ax = g.extension["axes"]
    # 684 coarse cells, or more where smooth mode needed extra nodes (grid_refine): roll count 1 either way.
    assert ax["roll"]["count"] == 1 and g.cell_count == ax["yaw"]["count"] * ax["pitch"]["count"] >= 684
    # Rolls actually turn the parts: at the cell of roll 90 a part turns by 90 degrees plus its own
    # rigid turn, which the solver says (the ghost's key view at roll 90 is drawn upright, so there
    # the two cancel: the view keeps the drawing, as the artist asked).
    model = files["ghostlike"][1]
    k = f.cell_index(0.0, 0.0, 90.0)
    sol = model_precompute(model).evaluate(euler_to_matrix(0.0, 0.0, 90.0))
    for i in range(len(f.parts)):
        expect = 90.0 + np.degrees(sol.turns[0, i])
        assert (f.roll_degrees(0, k, i) - expect + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-4)


def test_posed_model_between_poses_matches_solver(files):
    """Blending two poses' cells linearly (format page section 5) is the solver's answer at that time."""
    f, model = files["walker"]
    solver = model_precompute(model)
    scale, height = f.extension["modelScale"], f.extension["height"]
    assert f.extension["loop"] is True and f.extension["duration"] == pytest.approx(model.duration)
    for t in (0.25, 1.6, 2.5):  # inside pose 0-1, inside 1-2, and the loop's wrap from 2 back to 0
        shares = pose_shares(f, t)
        assert shares == [(k, pytest.approx(u)) for k, u in solver.pose_shares(t)]
        for k in (0, 100, 345, 683):
            sol = solver.evaluate(euler_to_matrix(*f.cell_angles(k)), time=t)
            for i in range(len(f.parts)):
                got = sum(u * placed(f, p, i)[k] for p, u in shares)
                err = np.linalg.norm(got - sol.shapes[i][0] * scale, axis=-1).max() / height
                assert err <= f.extension["fidelity"]["tolerance"]
                colors = sum(u * f.poses[p].colors[k, i] for p, u in shares)
                np.testing.assert_allclose(colors, sol.colors[0, i], atol=2e-5)


def test_smooth_mode_between_cells_within_one_percent(files):
    """The quality bar: at random views between cells, blending the 4 neighbouring cells is within 1% of height."""
    f, model = files["twoview"]
    solver = model_precompute(model)
    ext = f.extension
    ax = ext["axes"]
    scale, height = ext["modelScale"], ext["height"]
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(40):
        yaw, pitch = rng.uniform(-180, 180), rng.uniform(-80, 80)
        # The cells' angles from the axes ("values" on a refined axis), not the runtime's lookup.
        cells = [(cy, cp, wy * wp) for cy, wy in f.neighbours("yaw", yaw) for cp, wp in f.neighbours("pitch", pitch)]
        sol = solver.evaluate(euler_to_matrix(yaw, pitch, 0.0))
        for i in range(len(f.parts)):
            got = sum(w * placed(f, 0, i)[(cy * ax["pitch"]["count"] + cp)] for cy, cp, w in cells)
            worst = max(worst, np.linalg.norm(got - sol.shapes[i][0] * scale, axis=-1).max() / height)
    assert worst < 0.01


def test_other_steps_and_forced_roll(tmp_path):
    """--step 30 and --roll on: the axes, the count and the solver agreement still hold."""
    # The coarse layout is what is under test here: no extra nodes (test_grid_refine.py has those).
    options = ExportOptions(bake=BakeOptions(grid=GridOptions(step=30.0, roll="on"), refine=RefineOptions(enabled=False)))
    glb, report = export_doc(tmp_path, two_view_doc(), options)
    f = read_glb(glb)
    ax = f.extension["axes"]
    assert (ax["yaw"]["count"], ax["pitch"]["count"], ax["roll"]["count"]) == (12, 7, 12)
    assert f.extension["rollMode"] == "baked" and report.cells == 12 * 7 * 12
    model = read_model(tmp_path / "twoview.toon.json")
    angles, R = cell_rotations(f)
    sol = model_precompute(model).evaluate(R)
    _, _, rolls = matrix_to_euler(R)
    for i in range(len(f.parts)):
        err = np.linalg.norm(placed(f, 0, i) - sol.shapes[i] * f.extension["modelScale"], axis=-1).max()
        assert err <= 1e-3 * f.extension["height"]


def test_scale_option(tmp_path):
    options = ExportOptions(bake=BakeOptions(scale=2.0))
    glb, _ = export_doc(tmp_path, two_view_doc(), options)
    f = read_glb(glb)
    model = read_model(tmp_path / "twoview.toon.json")
    assert f.extension["modelScale"] == 2.0
    assert f.extension["height"] == pytest.approx(2.0 * model.height)
    # The base view's shape (POSITION plus the base weights' targets) is the rest shape, scaled.
    base = f.parts[0].rest + np.tensordot(f.parts[0].base_weights, f.parts[0].targets, axes=1)
    np.testing.assert_allclose(base, 2.0 * model_precompute(model).rest_shapes[0], atol=1e-5)
    # The layer spacing is a fraction of the height: it scales with the model.
    assert f.extension["layering"]["spacing"] == pytest.approx(0.002 * f.extension["height"])
    z = f.poses[0].translation[..., 2]
    assert z.max() == pytest.approx(f.extension["layering"]["spacing"] * (len(f.parts) - 1))


def test_tolerance_and_cap_drive_correctives(tmp_path):
    """A tighter tolerance needs more correctives; the cap is obeyed, and a miss is reported."""
    doc = big_doc(n_parts=3, rings=3, segments=16)  # key targets alone: ~0.08% of the height
    counts, met = {}, {}
    for tol, cap in ((1e-2, 8), (1e-4, 8), (1e-5, 8), (1e-5, 1)):
        options = ExportOptions(bake=BakeOptions(basis=MorphBasisOptions(tolerance=tol, max_correctives=cap)))
        glb, report = export_doc(tmp_path, doc, options, name=f"m{tol}_{cap}")
        f = read_glb(glb)
        counts[(tol, cap)] = [p.info["correctives"] for p in f.parts]
        met[(tol, cap)] = report.met
        assert all(c <= cap for c in counts[(tol, cap)])
        # The report and the file agree, and "met" means what it says.
        assert report.max_error == pytest.approx(f.extension["fidelity"]["maxError"], rel=1e-3)
        assert report.met == (report.max_error <= tol)
        if not report.met:
            assert any(c == cap for c in counts[(tol, cap)])
    assert counts[(1e-2, 8)] == [0, 0, 0] and met[(1e-2, 8)]
    assert sum(counts[(1e-4, 8)]) > 0 and met[(1e-4, 8)]
    assert sum(counts[(1e-5, 8)]) > sum(counts[(1e-4, 8)])
    assert counts[(1e-5, 1)] == [1, 1, 1] and not met[(1e-5, 1)]
