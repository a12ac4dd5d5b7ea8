"""three.js plays a posed file's pose blend: runtime/web/pose_blend.mjs (docs/file-format.md section 5's
recipe) and the plain AnimationMixer blend, both with the real three.js (tools/web/play_poses.mjs:
GLTFLoader in Node), against the Python reference Player (`toon25d.runtime.frame_update.Player`) and
the exact solver.

Files: every sample with more than one pose, and `swinger`, built here: two poses of the two-view
character in which the ear turns by 70 degrees and hides in the right view of the second pose, so
that both places where the mixer departs from the format show (the rotation, the visibility flag).

Queries, seeded per file: grid cells (`client_cells.pick_cells`: random cells and the key views'
cells) at random times over three loops, so that every interval between poses, the loop's wrap
back to the first pose and times outside [0, duration) are blended; and random views (smooth
mode: several cells) at random times, for the recipe only. The Player is asked the view and time;
its cells and weights are what the recipe is given (the cell lookup is section 2's, not the
recipe's), and the mixer plays the query's one cell. Parts hidden in the Player's frame are
compared only for visibility.

Node and tools/web/node_modules (three) are required: missing, the tests fail with what to install.
"""
import copy
import glob
import json
import os
import re
import shutil
import subprocess
import zlib

import numpy as np
import pytest

from client_cells import pick_cells
from export_models import write_doc
from factory import two_view_doc
from sample_files import REPO, SAMPLES, sample_glb
from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.exporter import export_model
from toon25d.runtime import load_character
from toon25d.runtime.frame_update import Player

pytestmark = pytest.mark.needs_node

WEB = os.path.join(REPO, "tools", "web")
DRIVER = os.path.join(WEB, "play_poses.mjs")
SETUP = "run bash tools/setup.sh --test (it installs Node's packages with npm ci --prefix tools/web)"
F32 = 2.0 ** -24  # float32 rounding, relative (half an ulp)
CELLS = 12  # random grid cells per file, besides the key views' cells
TIMES = 2  # random times per cell
VIEWS = 8  # random smooth-mode views per file


def posed_samples():
    """Names of the samples with more than one pose."""
    names = []
    for path in sorted(glob.glob(os.path.join(SAMPLES, "*.toon.json"))):
        with open(path) as f:
            if len(json.load(f).get("poses", [])) > 1:
                names.append(os.path.basename(path)[: -len(".toon.json")])
    return names


POSED = posed_samples() + ["swinger"]


def swinger_doc():
    """Two looping poses of the two-view character; in the second the ear is turned by 70 degrees
    and hidden in the right view (so near yaw 90 it is shown in one pose only)."""
    doc = two_view_doc()
    doc["name"] = "swinger"
    views = doc.pop("views")
    turned = copy.deepcopy(views)
    turned[0]["parts"]["ear"] = {"transform": {"rotate": 70}}
    turned[1]["parts"]["ear"] = {"transform": {"translate": [0.3, 0.1], "rotate": 90}, "hidden": True}
    doc["poses"] = [{"name": "rest", "time": 0.0, "views": views}, {"name": "turned", "time": 0.5, "views": turned}]
    doc["loop"] = True
    return doc


def node_executable():
    """The node executable; fails the test (never skips) naming what to install."""
    node = shutil.which("node")
    if not node:
        pytest.fail(f"Node is not installed (no node on PATH): {SETUP}")
    if not os.path.isfile(os.path.join(WEB, "node_modules", "three", "package.json")):
        pytest.fail(f"tools/web/node_modules has no three: {SETUP}")
    return node


def wrap_angle(a):
    """Radians into [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def z_angle(q):
    """The angle about +Z of (..., 4) quaternions x, y, z, w (radians)."""
    q = np.asarray(q, dtype=float)
    return 2.0 * np.arctan2(q[..., 2], q[..., 3])


class Played:
    """One posed file: the source model, the character, the Player's frames at the queries, the
    exact solver's vertices at the grid-cell queries, and play_poses.mjs's JSON."""

    def __init__(self, name, folder):
        node = node_executable()
        self.name = name
        if name == "swinger":
            source = write_doc(folder, swinger_doc())
            self.path = str(folder / "swinger.glb")
            export_model(source, self.path)
            self.model = read_model(source)
        else:
            self.path = sample_glb(name)
            self.model = read_model(os.path.join(SAMPLES, f"{name}.toon.json"))
        ch = self.character = load_character(self.path)
        self.player = Player(ch)
        rng = np.random.default_rng(zlib.crc32(name.encode()))
        # (view angles, time, grid cell or None): cells at blended times, then smooth-mode views.
        # A looping file over three loops (the wrap, and times before and after the first loop); else
        # between its first and last pose.
        t0 = ch.poses[0].time
        lo, hi = (t0 - ch.duration, t0 + 2.0 * ch.duration) if ch.loop else (t0, ch.poses[-1].time)
        self.asked = []
        for k in pick_cells(ch, CELLS, seed=zlib.crc32(name.encode())):
            for t in rng.uniform(lo, hi, TIMES):
                self.asked.append((ch.grid.cell_angles(k), float(t), k))
        for _ in range(VIEWS):
            view = (float(rng.uniform(-180, 180)), float(rng.uniform(-90, 90)), float(rng.uniform(-180, 180)))
            self.asked.append((view, float(rng.uniform(lo, hi)), None))
        self.frames = [self.player.update(*view, time=t).copy() for view, t, _ in self.asked]
        queries = [{"cells": [[int(c), float(w)] for c, w in f.cells], "time": t}
                   for f, (_, t, _) in zip(self.frames, self.asked)]
        run = subprocess.run([node, DRIVER, self.path], input=json.dumps(queries), capture_output=True,
                             text=True, timeout=120)
        if run.returncode != 0:
            pytest.fail(f"play_poses.mjs failed on {name} ({run.returncode}):\n{run.stderr[-4000:]}")
        self.out = json.loads(run.stdout)
        solver = model_precompute(self.model)
        self.exact = [None if k is None else
                      [s[0] * ch.model_scale for s in solver.evaluate(euler_to_matrix(*view)[None], time=t).shapes]
                      for view, t, k in self.asked]
        self.on_cells = [q for q, (_, _, k) in enumerate(self.asked) if k is not None]

    def three(self, how, q, i, key):
        """`how` ("recipe" or "mixer")'s value of `key` for part i at query q, float array."""
        a = np.array(self.out[how][q][i][key], dtype=float)
        return a.reshape(-1, 3) if key == "vertices" else a

    def vertex_error(self, how, q, i):
        """Largest 2D distance of part i's three.js vertices from the solver's at query q (scene units)."""
        v = self.three(how, q, i, "vertices")[:, :2]
        return float(np.linalg.norm(v - self.exact[q][i], axis=1).max())


@pytest.fixture(scope="module", params=POSED)
def played(request, tmp_path_factory):
    return Played(request.param, tmp_path_factory.mktemp(request.param))


def report(name, **figures):
    print(f"three.js poses {name}: " + ", ".join(f"{k} {v:.3g}" for k, v in figures.items()))


def test_docs_hold_the_module_verbatim():
    """docs/file-format.md section 5 gives the recipe to copy: its js block is pose_blend.mjs's code
    (all of the module after its header comment), so the tested code is the documented code."""
    with open(os.path.join(REPO, "runtime", "web", "pose_blend.mjs")) as f:
        lines = f.read().split("\n")
    code = "\n".join(lines[next(n for n, line in enumerate(lines) if not line.startswith("//")):]).strip()
    with open(os.path.join(REPO, "docs", "file-format.md")) as f:
        page = f.read()
    section = page[page.index("## 5. Poses"):page.index("## 6. ")]
    blocks = [b for b in re.findall(r"```js\n(.*?)```", section, re.S) if "createPoseBlend" in b]
    assert len(blocks) == 1, "section 5 has one js block with createPoseBlend"
    body = "\n".join(line for line in blocks[0].split("\n") if not line.startswith("// ")).strip()
    assert body == code, "docs/file-format.md section 5's code is not runtime/web/pose_blend.mjs's"


def test_there_is_a_posed_sample():
    # The comparison is only as good as its files: the samples must keep a posed model.
    assert posed_samples(), "no sample in samples/ has more than one pose"


def test_recipe_pose_shares_are_the_players(played):
    """pose_blend.mjs's poseShares (a port of pose_timeline.pose_shares): the same poses, the same
    weights, at every time asked (outside [0, duration) too)."""
    for frame, shares in zip(played.frames, played.out["shares"]):
        assert [p for p, _ in shares] == [p for p, _ in frame.poses]
        # Both compute u in float64 from the same times; fmod and % agree exactly, the rest rounds.
        np.testing.assert_allclose([u for _, u in shares], [u for _, u in frame.poses], rtol=0, atol=1e-12)
    blended = sum(len(f.poses) == 2 and min(u for _, u in f.poses) > 0.01 for f in played.frames)
    assert blended >= len(played.frames) // 2, "most queries must blend two poses"


def test_recipe_node_values_match_the_player(played):
    """The recipe's node translation, roll, morph weights, visibility and material color at every
    query are the Player's (grid cells and smooth-mode views)."""
    ch = played.character
    worst = dict(translation=0.0, roll=0.0, weights=0.0, color=0.0, opacity=0.0)
    for q, frame in enumerate(played.frames):
        # The Player sums float32 table rows in float32 (at most 16 rows: each term and each partial
        # sum rounds once); the recipe sums the same float32 keys in float64.
        alpha = frame.color_srgb[:, 3]
        for i, part in enumerate(ch.parts):
            where = f"{played.name} query {q} (time {frame.time:.4g}) part {part.name!r}"
            scale = played.three("recipe", q, i, "scale")
            edge = abs(alpha[i] - ch.hidden_alpha) <= 32 * F32  # on the threshold, either side is right
            if not edge:
                assert (scale == 1.0).all() if frame.visible[i] else (scale == 0.0).all(), where
            if not frame.visible[i]:
                continue
            t, t_ref = played.three("recipe", q, i, "position"), frame.translation[i]
            np.testing.assert_allclose(t, t_ref, rtol=0, atol=32 * F32 * max(1.0, np.abs(t_ref).max()), err_msg=where)
            worst["translation"] = max(worst["translation"], np.abs(t - t_ref).max())
            # Roll: the Player's atan2 of float32 sums of float32 cos and sin, a vector of length m
            # (m >= cos(d / 2) for poses d apart): its angle is off by the sums' rounding over m.
            m = float(np.hypot(*frame.values[i, 3:5].astype(float)))
            d = abs(wrap_angle(z_angle(played.three("recipe", q, i, "quaternion")) - np.radians(frame.part_roll[i])))
            assert d <= 32 * F32 / m, f"{where}: roll {d:.3g} rad from the Player's"
            worst["roll"] = max(worst["roll"], d)
            w, w_ref = played.three("recipe", q, i, "weights"), frame.weights[i, :len(part.targets)]
            assert w.shape == w_ref.shape, where
            if w.size:
                np.testing.assert_allclose(w, w_ref, rtol=0, atol=32 * F32, err_msg=where)  # weights in [0, 1]
                worst["weights"] = max(worst["weights"], np.abs(w - w_ref).max())
            # Color: the blended sRGB (the same float32 rounding) times the steepest slope of sRGB to
            # linear (2.275 at 1), plus three.js's 10-digit constants of that conversion.
            c, c_ref = played.three("recipe", q, i, "color"), frame.color_linear[i, :3]
            np.testing.assert_allclose(c, c_ref, rtol=0, atol=2.275 * 32 * F32 + 1e-9, err_msg=where)
            worst["color"] = max(worst["color"], np.abs(c - c_ref).max())
            o = float(played.out["recipe"][q][i]["opacity"])
            assert abs(o - alpha[i]) <= 32 * F32, where
            worst["opacity"] = max(worst["opacity"], abs(o - alpha[i]))
    report(f"{played.name} recipe vs Player", **worst)


def test_recipe_vertices_within_the_file_fidelity(played):
    """At grid cells and blended times, the recipe's morphed vertices (three.js's node matrix on its
    CPU-morphed vertices) are the Player's placed vertices to float32, and within the file's recorded
    fidelity.maxError of the exact solver."""
    ch = played.character
    size = max(ch.height, max(np.abs(p.rest).max() for p in ch.parts))
    # The Player's translation, angle and weights are each off by up to 32 F32 (above); its rest
    # shape and targets are the same float32 values as three.js's, together under the character's
    # size; three.js's matrix and morphing add float64 rounding only.
    f32 = 3 * 32 * F32 * size
    max_error = ch.fidelity["maxError"] * ch.height
    vs_player = vs_solver = player_vs_solver = 0.0
    for q in played.on_cells:
        frame = played.frames[q]
        for i in np.flatnonzero(frame.visible):
            where = f"{played.name} query {q} (time {frame.time:.4g}) part {ch.parts[i].name!r}"
            mine = played.three("recipe", q, i, "vertices")[:, :2]
            np.testing.assert_allclose(mine, frame.placed(i), rtol=0, atol=f32, err_msg=where)
            vs_player = max(vs_player, np.abs(mine - frame.placed(i)).max())
            d = played.vertex_error("recipe", q, i)
            vs_solver = max(vs_solver, d)
            player_vs_solver = max(player_vs_solver, float(np.linalg.norm(frame.placed(i) - played.exact[q][i], axis=1).max()))
            assert d <= max_error + f32, (f"{where}: {100 * d / ch.height:.4g}% of the height from the solver, "
                                          f"the file records maxError {100 * ch.fidelity['maxError']:.4g}%")
    report(played.name, recipe_vs_player=vs_player, recipe_vs_solver_pct=100 * vs_solver / ch.height,
           player_vs_solver_pct=100 * player_vs_solver / ch.height, file_max_error_pct=100 * ch.fidelity["maxError"])


def test_plain_mixer_is_off_by_more_than_the_recipe(played):
    """The plain AnimationMixer blend (the pose clips with their shares as action weights): its
    translations and morph weights are the recipe's (both linear), its rotations are the slerp of the
    two poses' angles (linear in the angle, the short way round) instead of the circle blend, and its
    scales are the blended 0/1 visibility flags; so its vertices are farther from the solver."""
    ch = played.character
    mixer_error = recipe_error = 0.0
    rotation_gap = shrunk = 0.0
    for q in played.on_cells:
        frame, shares, k = played.frames[q], played.out["shares"][q], played.asked[q][2]
        assert played.out["mixer"][q] is not None, "a grid-cell query is played by the mixer"
        for i, part in enumerate(ch.parts):
            where = f"{played.name} query {q} (time {frame.time:.4g}) part {part.name!r}"
            flags = sum(u * float(ch.poses[p].visible[k, i]) for p, u in shares)
            # Scale: the mixer lerps the file's exact 0/1 keys in float64.
            np.testing.assert_allclose(played.three("mixer", q, i, "scale"), flags, rtol=0, atol=1e-12, err_msg=where)
            if not frame.visible[i]:
                continue
            shrunk = max(shrunk, 1.0 - flags)
            for key in ("position", "weights"):
                # Linear in both, from the same float32 keys in float64: the mixer's weighted lerps
                # round differently from the recipe's weighted sum, at float64.
                np.testing.assert_allclose(played.three("mixer", q, i, key), played.three("recipe", q, i, key),
                                           rtol=0, atol=1e-12, err_msg=f"{where} {key}")
            angles = [(ch.poses[p].roll[k, i], u) for p, u in shares]
            slerp = angles[0][0] + (angles[1][1] * wrap_angle(angles[1][0] - angles[0][0]) if len(angles) == 2 else 0.0)
            mixer_angle = z_angle(played.three("mixer", q, i, "quaternion"))
            # three.js slerps the float32 keys in float64; the loader's angle is of the same keys.
            assert abs(wrap_angle(mixer_angle - slerp)) <= 16 * F32, f"{where}: the mixer's rotation is not the slerp"
            rotation_gap = max(rotation_gap, abs(wrap_angle(mixer_angle - z_angle(played.three("recipe", q, i, "quaternion")))))
            mixer_error = max(mixer_error, played.vertex_error("mixer", q, i))
            recipe_error = max(recipe_error, played.vertex_error("recipe", q, i))
    report(f"{played.name} plain mixer", mixer_vs_solver_pct=100 * mixer_error / ch.height,
           recipe_vs_solver_pct=100 * recipe_error / ch.height, file_max_error_pct=100 * ch.fidelity["maxError"],
           rotation_gap_deg=np.degrees(rotation_gap), largest_shrink=shrunk)
    assert mixer_error > recipe_error, "the plain mixer is no farther from the solver than the recipe"
    assert rotation_gap > 0.0 or shrunk > 0.0
