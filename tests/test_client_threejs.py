"""three.js as a real client: every sample (and the SVG sample pebble) loaded by three.js's GLTFLoader
in Node and played by its AnimationMixer at grid cells (tools/web/play_cells.mjs), against what the
file stores (`client_cells.file_cells`) and what the exact solver gives (`client_cells.solver_cells`).

Each file is exported and played once per session (`played`): its pose 0 cells from
`client_cells.pick_cells` (seeded, plus the cells of the key views), the same cells in every pose.
A cell's values are compared only where the part is visible in it (a hidden part has scale 0; its
other values are whatever the file keeps there). Nothing here assumes that parts share a rotation,
that weights lie in some range, or how many poses a model has.

Colors: three.js drops KHR_animation_pointer channels, so its materials keep the file's base
colors (`test_threejs_keeps_base_colors` asserts just that, so that it fails the day three.js
plays those channels); tools/web/color_tracks.mjs rebuilds the color tracks from the file's color
table (`test_color_recipe_plays_the_color_table`).

Node and tools/web/node_modules (three) are required: missing, the tests fail with what to install.
"""
import functools
import json
import os
import shutil
import subprocess
import zlib

import numpy as np
import pytest

from client_cells import CLIENT_MODELS, client_model, file_cells, pick_cells, visible_parts
from sample_files import REPO, split_glb
from toon25d.runtime import load_character

pytestmark = pytest.mark.needs_node

WEB = os.path.join(REPO, "tools", "web")
PLAYER = os.path.join(WEB, "play_cells.mjs")
SETUP = "run bash tools/setup.sh --test (it installs Node's packages with npm ci --prefix tools/web)"
NAMES = CLIENT_MODELS
CELLS = 16  # random cells per file, besides the key views' cells
F32 = 2.0 ** -24  # float32 rounding, relative (half an ulp)



def node_and_three():
    """The node executable; fails the test (never skips) naming what to install."""
    node = shutil.which("node")
    if not node:
        pytest.fail(f"Node is not installed (no node on PATH): {SETUP}")
    if not os.path.isfile(os.path.join(WEB, "node_modules", "three", "package.json")):
        pytest.fail(f"tools/web/node_modules has no three: {SETUP}")
    return node


class Played:
    """One file played by three.js: the character (the file read by toon25d.runtime), the source
    model, the cells, and play_cells.mjs's JSON."""

    def __init__(self, name):
        node = node_and_three()
        self.name = name
        self.model, self.path = client_model(name)
        self.character = load_character(self.path)
        self.cells = pick_cells(self.character, CELLS, seed=zlib.crc32(name.encode()))
        run = subprocess.run([node, PLAYER, self.path, "--color-tracks"], input=json.dumps(self.cells),
                             capture_output=True, text=True, timeout=120)
        if run.returncode != 0:
            pytest.fail(f"play_cells.mjs failed on {name} ({run.returncode}):\n{run.stderr[-4000:]}")
        self.stderr = run.stderr
        self.out = json.loads(run.stdout)
        self.doc, self.bin = split_glb(open(self.path, "rb").read())

    def three(self, pose, part, key):
        """three.js's values of `key` for part `part` at the cells of pose `pose`, (N, ...) array."""
        rows = self.out["poses"][pose]["parts"][part][key]
        a = np.array(rows, dtype=float)
        if key == "vertices":
            a = a.reshape(len(rows), -1, 3)
        if key == "weights":
            a = a.reshape(len(rows), -1)
        return a

    def accessor(self, index):
        """A float accessor of the file, (count, components) float64 (tightly packed, as the exporter writes)."""
        acc = self.doc["accessors"][index]
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
        assert acc["componentType"] == 5126 and "sparse" not in acc
        view = self.doc["bufferViews"][acc["bufferView"]]
        assert view.get("byteStride", 4 * n) == 4 * n
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        return np.frombuffer(self.bin, "<f4", acc["count"] * n, start).reshape(-1, n).astype(float)

    def pointer_colors(self, pose):
        """(N, P, 4) linear RGBA at the cells: what a client with KHR_animation_pointer shows (the pose
        animation's baseColorFactor channels, or the material's factor where a part has none)."""
        ext = self.doc["extensions"]["TOON25D_view_grid"]
        anim = self.doc["animations"][ext["poses"][pose]["animation"]]
        by_material = {}
        for ch in anim["channels"]:
            pointer = ch["target"].get("extensions", {}).get("KHR_animation_pointer", {}).get("pointer", "")
            if pointer.endswith("/pbrMetallicRoughness/baseColorFactor"):
                by_material[int(pointer.split("/")[2])] = self.accessor(anim["samplers"][ch["sampler"]]["output"])
        colors = []
        for part in ext["parts"]:
            m = part["material"]
            if m in by_material:
                colors.append(by_material[m][self.cells])
            else:
                base = self.doc["materials"][m]["pbrMetallicRoughness"].get("baseColorFactor", [1, 1, 1, 1])
                colors.append(np.tile(base, (len(self.cells), 1)))
        return np.stack(colors, axis=1)


@functools.lru_cache(maxsize=None)
def played(name):
    return Played(name)


def srgb_to_linear(c):
    """docs/file-format.md's conversion (three.js's SRGBToLinear, to its 10-digit constants)."""
    c = np.asarray(c, dtype=float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def report(name, **figures):
    print(f"three.js {name}: " + ", ".join(f"{k} {v:.3g}" for k, v in figures.items()))


# ---- the file's structure as three.js sees it --------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_threejs_sees_the_parts_and_pose_clips(name):
    run = played(name)
    ch, out = run.character, run.out
    ext = run.doc["extensions"]["TOON25D_view_grid"]
    assert [p["name"] for p in out["parts"]] == [p.name for p in ch.parts]
    assert [p["node"] for p in out["parts"]] == [p["node"] for p in ext["parts"]]
    for mine, part in zip(out["parts"], ch.parts):
        assert mine["vertexCount"] == len(part.rest) and mine["targetCount"] == len(part.targets)
        assert mine["targetCount"] == 0 or mine["morphTargetsRelative"]
    assert len(out["poses"]) == len(ch.poses)
    for pose, tables in zip(out["poses"], ch.poses):
        assert pose["clip"] == run.doc["animations"][pose["animation"]]["name"]
        assert pose["clip"] in ("view_grid", f"view_grid:{tables.name}")
        # The clip is exactly cellCount cells long: (k + 0.5) s is inside it for every cell.
        assert pose["duration"] == ch.cell_count * 1.0
    assert "THREE.GLTFLoader" not in run.stderr, run.stderr


# ---- transforms and weights against the file ---------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_threejs_transforms_and_weights_match_the_file(name):
    run = played(name)
    ch = run.character
    worst = dict(translation=0.0, rotation=0.0, scale=0.0, weights=0.0)
    for pose in range(len(ch.poses)):
        ref = file_cells(ch, pose, run.cells)
        vis = ref["visible"]
        for i, part in enumerate(ch.parts):
            where = f"{name} pose {pose} part {part.name!r}"
            # Scale: 0 or 1 in the file, both exact in float32; checked in every cell (hidden too).
            s = run.three(pose, i, "scale")
            np.testing.assert_allclose(s, ref["scale"][:, i], rtol=0, atol=F32, err_msg=where)
            worst["scale"] = max(worst["scale"], np.abs(s - ref["scale"][:, i]).max())
            v = vis[:, i]
            if not v.any():
                continue
            # Translation: three.js copies the file's float32 keys; the reference is the same float32
            # values in float64. One float32 rounding at the values' magnitude is allowed.
            t, t_ref = run.three(pose, i, "position")[v], ref["translation"][v, i]
            np.testing.assert_allclose(t, t_ref, rtol=0, atol=F32 * max(1.0, np.abs(t_ref).max()), err_msg=where)
            worst["translation"] = max(worst["translation"], np.abs(t - t_ref).max())
            # Rotation: three.js has the file's float32 quaternion, the reference the unit quaternion
            # of its angle (the loader's roll): they differ by the float32 key's rounding and its
            # distance from unit length, a few float32 ulps of 1. Compared componentwise with the sign
            # of the reference (q and -q are the same rotation); any axis, any per-part rotation.
            q, q_ref = run.three(pose, i, "quaternion")[v], ref["rotation"][v, i]
            sign = np.where(np.sum(q * q_ref, axis=-1) < 0, -1.0, 1.0)[:, None]
            np.testing.assert_allclose(q * sign, q_ref, rtol=0, atol=8 * F32, err_msg=where)
            worst["rotation"] = max(worst["rotation"], np.abs(q * sign - q_ref).max())
            # Morph weights: three.js copies the file's float32 keys (one influence per target).
            w, w_ref = run.three(pose, i, "weights")[v], ref["weights"][i][v]
            assert w.shape == w_ref.shape, where
            if w.size:
                np.testing.assert_allclose(w, w_ref, rtol=0, atol=F32 * max(1.0, np.abs(w_ref).max()),
                                           err_msg=where)
                worst["weights"] = max(worst["weights"], np.abs(w - w_ref).max())
    report(name, **worst)


# ---- morphed vertices against the file and the solver ------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_threejs_vertices_match_the_file_and_the_solver(name):
    run = played(name)
    ch = run.character
    max_error = ch.fidelity["maxError"] * ch.height
    # float32 allowance for the placed vertices: the rest shape, targets, weights and node keys are
    # float32 (rounded at most half an ulp each of values up to the character's size), and three.js
    # builds the node matrix from the raw float32 quaternion, which is a few ulps off unit length.
    size = max(ch.height, max(np.abs(p.rest).max() for p in ch.parts))
    f32 = 16 * F32 * size
    vs_file = vs_solver = 0.0
    for pose, i, v, ref, exact, where in visible_parts(ch, run.model, run.cells, name):
        mine = run.three(pose, i, "vertices")[v]
        file_v = ref["vertices"][i][v]
        np.testing.assert_allclose(mine, file_v, rtol=0, atol=f32, err_msg=where)
        vs_file = max(vs_file, np.abs(mine - file_v).max())
        # Against the exact solver: the file is within its fidelity.maxError (a fraction of the
        # height; a vertex's 2D distance) at every cell; plus the float32 allowance.
        d = np.linalg.norm(mine[..., :2] - exact[i][v], axis=-1)
        vs_solver = max(vs_solver, d.max())
        assert d.max() <= max_error + f32, (
            f"{where}: {d.max() / ch.height:.3g} of the height from the solver, file says "
            f"maxError {ch.fidelity['maxError']:.3g}")
    report(name, vertices_vs_file=vs_file, vertices_vs_solver_over_height=vs_solver / ch.height,
           file_max_error=ch.fidelity["maxError"])


# ---- colors -----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_threejs_keeps_base_colors(name):
    """three.js 0.170's GLTFLoader skips animation channels without a target node, i.e. every
    KHR_animation_pointer channel, so playing a pose clip never changes a material's color: it stays
    the file's baseColorFactor (the base view's color) in every cell. Asserted as it is, not as it
    should be: the day three.js plays KHR_animation_pointer, this test fails and tells us that the
    recipe of color_tracks.mjs is no longer needed."""
    run = played(name)
    ch, out = run.character, run.out
    for pose in range(len(ch.poses)):
        assert len(out["poses"][pose]["tracks"]) == 4 * ch.part_count, "only the node tracks"
        pointer = run.pointer_colors(pose)
        for i, base in enumerate(out["parts"]):
            factor = run.doc["materials"][run.doc["extensions"]["TOON25D_view_grid"]["parts"][i]["material"]]
            factor = factor["pbrMetallicRoughness"].get("baseColorFactor", [1, 1, 1, 1])
            # The loader's color is the factor (linear) in float64 from the JSON's decimal: exact
            # up to float32 (three.js's Color keeps doubles; the factor was written from float32).
            np.testing.assert_allclose(base["color"], factor[:3], rtol=0, atol=F32)
            np.testing.assert_allclose(base["opacity"], factor[3], rtol=0, atol=F32)
            np.testing.assert_array_equal(run.three(pose, i, "color"), np.tile(base["color"], (len(run.cells), 1)))
            np.testing.assert_array_equal(run.three(pose, i, "opacity"), np.full(len(run.cells), base["opacity"]))
        # What the gap costs: how far the base colors are from the file's colors in visible cells.
        shown = np.array([[p["color"] + [p["opacity"]] for p in out["parts"]]])
        gap = np.where(ch.poses[pose].visible[run.cells][..., None], np.abs(pointer - shown), 0.0)
        report(f"{name} pose {pose}", rgb_gap=gap[..., :3].max(), alpha_gap=gap[..., 3].max())
        if not any(p.get("colorAnimated") for p in run.doc["extensions"]["TOON25D_view_grid"]["parts"]):
            assert gap.max() <= F32, "no color varies, so the base colors are right"


@pytest.mark.parametrize("name", NAMES)
def test_color_recipe_plays_the_color_table(name):
    """color_tracks.mjs's tracks, played with the pose clips: every part's material color (linear)
    and opacity at each cell are the color table's (sRGB, 16 bits) converted, and they are what a
    KHR_animation_pointer client would show from the file's linear channels."""
    run = played(name)
    ch, out = run.character, run.out
    worst_table = worst_pointer = 0.0
    for pose, tables in enumerate(ch.poses):
        table = tables.colors[run.cells]  # (N, P, 4) sRGB straight alpha, as read from the 16-bit accessor
        expect = np.concatenate([srgb_to_linear(table[..., :3]), table[..., 3:]], axis=-1)
        pointer = run.pointer_colors(pose)
        recipe = out["poses"][pose]["recipe"]
        got = np.stack([np.concatenate([np.array(r["color"]), np.array(r["opacity"])[:, None]], axis=1)
                        for r in recipe], axis=1)
        # Against the table: the same 16-bit values, converted in float64, stored in float32 tracks
        # (colors are at most 1: a float32 rounding is at most 2^-25 absolute).
        np.testing.assert_allclose(got, expect, rtol=0, atol=2 * F32, err_msg=f"{name} pose {pose}")
        worst_table = max(worst_table, np.abs(got - expect).max())
        # Against the file's linear channels (float32, from the source colors): the table's 16-bit
        # rounding (1/131070 in sRGB) times the largest slope of sRGB -> linear (2.4 / 1.055 *
        # (1.055 / 1.055)^1.4 = 2.275 at 1), plus float32. Where the part is visible: a hidden part's
        # color is not shown.
        vis = tables.visible[run.cells][..., None]
        tol = 2.275 / 131070 + 4 * F32
        diff = np.where(vis, np.abs(got - pointer), 0.0)
        assert diff.max() <= tol, f"{name} pose {pose}: {diff.max():.3g} from the KHR_animation_pointer channels"
        worst_pointer = max(worst_pointer, diff.max())
    report(name, recipe_vs_table=worst_table, recipe_vs_pointer_channels=worst_pointer)
