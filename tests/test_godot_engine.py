"""The Godot addon in a real engine: Debian's Godot 3.2.3 server build (godot3-server).

Every sample is exported (`toon25d export`, once per session) and imported into a
throwaway Godot 3 project; then `runtime/godot/tests/engine_check.gd` runs in the
engine and reports, exactly (floats as hex doubles), per file:

1. the tables the addon's own reader (`gltf_tables.gd`) builds from the file's bytes;
2. the imported scene, its animations sought to the middle of sampled cells: every part
   node's transform and blend-shape weights, and its material color;
3. the addon's view logic (`view_table.gd`) at seeded random rotations, times and both
   modes, and what `view_apply.gd` leaves on the imported nodes;
4. the angle, rotation and pose-time helpers on given inputs.

Python compares all of it against the Python reference runtime (`toon25d.runtime`:
`load_character` reads the file, `Player` computes a frame) and numpy.

What Godot 3 cannot show (so the Godot 4 node is checked by gdparse/gdlint only, in
test_godot_addon.py): KHR_materials_unlit, the root extension and KHR_animation_pointer
are ignored by its importer; GLTFDocumentExtension does not exist there.
"""
import json
import math
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from toon25d.runtime import part_table as pt
from toon25d.runtime.angles import euler_to_matrix as ref_euler_to_matrix
from toon25d.runtime.angles import matrix_angles as ref_matrix_angles
from toon25d.runtime.colors import srgb_to_linear as ref_srgb_to_linear
from toon25d.runtime.frame_update import Player
from toon25d.runtime.load import load_character
from toon25d.runtime.pose_timeline import pose_shares as ref_pose_shares

GODOT3 = shutil.which("godot3-server")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="session", autouse=True)
def godot3_installed():
    """The real engine or a failure that says what to install (never a silent skip)."""
    if GODOT3 is None:
        pytest.fail("Godot 3 server is not installed (godot3-server): run bash tools/setup.sh --test")

REPO = Path(__file__).resolve().parent.parent
ADDON = REPO / "runtime" / "godot" / "addons" / "toon25d"
# The addon files that parse in Godot 3 too (the node, the import extension and the
# editor plugin are Godot 4 scripts: the Godot 3 project must not see them).
PORTABLE = ["view_table.gd", "gltf_tables.gd", "view_apply.gd"]
ENGINE_CHECK = REPO / "runtime" / "godot" / "tests" / "engine_check.gd"
SAMPLES = sorted((REPO / "samples").glob("*.toon.json"))

# Godot 3 resamples translation/rotation tracks at animation/fps (a float time that
# accumulates 1/fps), then interpolates linearly between those keys. A STEP cell of
# 1 s sampled in its middle reads the cell's own value as long as the baked keys on
# both sides of the middle lie inside the cell: fps >= 3. 4 leaves a margin and keeps
# the 24,624-cell ghost's import at ~100k keys per track (the default 15 would be
# ~370k). The optimizer must be off: its default max linear error (0.05) is 25 times
# the layer spacing (0.002) and would merge the cells' steps.
IMPORT_FPS = 4
IMPORT_TIMEOUT = 900  # seconds, every sample imported (about 40 s here, 2 cores)
CHECK_TIMEOUT = 300  # the GDScript check of every file (about 10 s here)
SEED = 25

CELLS_PER_FILE = 40
RANDOM_VIEWS = 24  # random rotations per file, each in both modes
FIXED_ANGLES = [  # named views, the gimbal poles, the yaw seam, mid-cell angles
    (0, 0, 0), (90, 0, 0), (-90, 0, 0), (180, 0, 0), (0, 90, 0), (0, -90, 0),
    (40, 90, 30), (-179.99, 12.3, 179.99), (12.5, -47.3, 33.3), (-63.1, 80.2, -101.7),
]

# --- tolerances, with their reasons ------------------------------------------------
# The addon's reader turns the same float32 numbers into doubles: exact. Colors are
# 16-bit normalized (the reference may divide in float32): 1e-7.
TABLE_ATOL = 0.0
COLOR_TABLE_ATOL = 1e-7
ROLL_TABLE_ATOL = 1e-6  # radians: 2 atan2(qz, qw) of float32 quaternion components
# The reference blends its float32 table in float32 (numpy dot of <= 16 rows); the
# addon in double from the same float32 numbers: the difference is float32 rounding
# of a <= 16-term weighted sum, under 16 * 2^-24 (1e-6) of the largest magnitude.
BLEND_RTOL = 2e-6
ANGLE_ATOL = 1e-9  # degrees: the same double formulas (asin, atan2) on both sides
ROLL_BLEND_ATOL = 1e-4  # degrees: atan2 of float32 cos/sin sums (1e-7 / |sum| rad)
# Godot 3 node state is float32 (Vector3, Basis, Color, blend-shape weights).
NODE_ATOL = 2e-6
NODE_ROLL_ATOL = 2e-5  # degrees: a roll through Basis(axis, angle) and back in float32
# Imported material: albedo = to_srgb(baseColorFactor) in float32 (1e-6); the table
# color is the exporter's sRGB in 16 bits (1/131070 = 7.6e-6) before it went linear.
ALBEDO_LINEAR_ATOL = 2e-6
ALBEDO_TABLE_ATOL = 2e-5


# --- helpers -----------------------------------------------------------------------
def run_engine(args, timeout, env=None, what="godot3-server"):
    """Run Godot 3; on a timeout (a GDScript error never quits) fail with its output."""
    cmd = [GODOT3] + [str(a) for a in args]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        err = (e.stderr or b"").decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        pytest.fail(f"{what} did not finish in {timeout} s: {' '.join(cmd)}\n{out[-6000:]}\n{err[-6000:]}")
    return p


def decode(v):
    """The report's JSON with its "#d:" hex floats (Godot's var2bytes) back to floats."""
    if isinstance(v, str) and v.startswith("#d:"):
        raw = bytes.fromhex(v[3:])
        header = struct.unpack("<I", raw[:4])[0]
        assert header & 0xFFFF == 3, v
        return struct.unpack("<d", raw[4:12])[0] if header & (1 << 16) else struct.unpack("<f", raw[4:8])[0]
    if isinstance(v, list):
        return [decode(x) for x in v]
    if isinstance(v, dict):
        return {k: decode(x) for k, x in v.items()}
    return v


def glb_json(path):
    data = Path(path).read_bytes()
    n = struct.unpack("<I", data[12:16])[0]
    return json.loads(data[20:20 + n])


def random_rotations(rng, n):
    """Uniform random rotations (unit quaternions from a 4D normal)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def wrap_deg(a):
    return (a + 180.0) % 360.0 - 180.0


def near_limited_tie(character, yaw, pitch, roll):
    """Whether a canonical angle is within 1e-6 degrees of a limited-mode rounding boundary
    (where the last bit of a double decides the cell: such views are not compared)."""
    axes = [(character.grid.yaw, yaw), (character.grid.pitch, pitch)]
    if character.grid.roll_mode == "baked":
        axes.append((character.grid.roll, roll))
    else:
        axes.append((character.grid.yaw, roll))  # the root roll snaps to the step
    for axis, a in axes:
        f = (a - axis.start) / axis.step + 0.5
        if abs(f - round(f)) * axis.step < 1e-6:
            return True
    return False


def base_cell(character):
    """The cell of the base view, or None if the base view is not on the grid."""
    name = character.extension.get("baseView")
    for k in character.key_views:
        if k.name == name and k.pose == 0:
            ref = Player(character).update(k.yaw, k.pitch, k.roll, 0.0, "limited")
            cell = ref.cells[0][0]
            y, p, r = character.grid.cell_angles(cell)
            if np.allclose(euler_to_matrix_np(y, p, r if character.grid.roll_mode == "baked" else 0.0),
                           euler_to_matrix_np(k.yaw, k.pitch, k.roll), atol=1e-9):
                return cell
    return None


def euler_to_matrix_np(yaw, pitch, roll):
    return np.asarray(ref_euler_to_matrix(yaw, pitch, roll), dtype=float)


# --- fixtures ------------------------------------------------------------------------
# (camera position, camera up, character turn about +Y in degrees, expected (yaw, pitch, roll)),
# the character at the origin facing +Z: the named views (front, sides, back, top, bottom) seen from real engine nodes.
NAMED_PLACEMENTS = [
    ([0, 0, 5], [0, 1, 0], 0, (0, 0, 0)),  # front
    ([5, 0, 0], [0, 1, 0], 0, (-90, 0, 0)),  # camera on the character's left: its left side
    ([-5, 0, 0], [0, 1, 0], 0, (90, 0, 0)),  # its right side
    ([0, 0, -5], [0, 1, 0], 0, (180, 0, 0)),  # back
    ([0, 5, 0], [0, 0, -1], 0, (0, 90, 0)),  # above, screen-up toward its back: top
    ([0, -5, 0], [0, 0, 1], 0, (0, -90, 0)),  # bottom
    ([0, 0, 5], [0, 1, 0], 90, (90, 0, 0)),  # the character turned to its left shows its right side
    ([0, 0, 5], [1, 0, 0], 0, (0, 0, 90)),  # the camera rolled: screen-up is the character's +X
]


@pytest.fixture(scope="session")
def exported(tmp_path_factory):
    """Every sample exported with the defaults: {name: path}."""
    out = tmp_path_factory.mktemp("godot_glb")
    p = subprocess.run([sys.executable, "-m", "toon25d", "export", *map(str, SAMPLES), "-o", str(out), "-j", "2"],
                       capture_output=True, text=True, timeout=1200)
    assert p.returncode == 0, p.stdout + p.stderr
    files = {path.name[:-len(".glb")]: path for path in sorted(out.glob("*.glb"))}
    assert sorted(files) == sorted(s.name[:-len(".toon.json")] for s in SAMPLES)
    return files


IMPORT_TEMPLATE = """[remap]

importer="scene"

[deps]

source_file="res://{name}.glb"

[params]

nodes/root_type="Spatial"
nodes/root_name="Scene Root"
nodes/root_scale=1.0
nodes/custom_script=""
nodes/storage=0
nodes/use_legacy_names=false
materials/location=1
materials/storage=0
materials/keep_on_reimport=true
meshes/compress=false
meshes/ensure_tangents=false
meshes/storage=0
meshes/light_baking=0
meshes/lightmap_texel_size=0.1
skins/use_named_skins=true
external_files/store_in_subdir=false
animation/import=true
animation/fps={fps}
animation/filter_script=""
animation/storage=false
animation/keep_custom_tracks=true
animation/optimizer/enabled=false
animation/optimizer/max_linear_error=0.05
animation/optimizer/max_angular_error=0.01
animation/optimizer/max_angle=22
animation/optimizer/remove_unused_tracks=false
animation/clips/amount=0
"""

EXPORT_PRESETS = """[preset.0]

name="pck"
platform="Linux/X11"
runnable=true
custom_features=""
export_filter="all_resources"
include_filter=""
exclude_filter=""
export_path=""
patch_list=PoolStringArray(  )
script_export_mode=1
script_encryption_key=""

[preset.0.options]

"""


@pytest.fixture(scope="session")
def project(exported, tmp_path_factory):
    """A throwaway Godot 3 project with every sample imported."""
    root = tmp_path_factory.mktemp("godot3_project")
    (root / "project.godot").write_text('config_version=4\n\n[application]\n\nconfig/name="toon25d engine check"\n')
    (root / "export_presets.cfg").write_text(EXPORT_PRESETS)
    (root / "addons" / "toon25d").mkdir(parents=True)
    for name in PORTABLE:
        shutil.copy(ADDON / name, root / "addons" / "toon25d" / name)
    shutil.copy(ENGINE_CHECK, root / "engine_check.gd")
    for name, path in exported.items():
        shutil.copy(path, root / f"{name}.glb")
        (root / f"{name}.glb.import").write_text(IMPORT_TEMPLATE.format(name=name, fps=IMPORT_FPS))
    # `--editor --quit` imports and never exits in 3.2.3; exporting a pack imports, then exits.
    p = run_engine(["--path", root, "--export-pack", "pck", root / "out.pck"], IMPORT_TIMEOUT, what="import")
    imported = {s.name.split(".glb-")[0] for s in (root / ".import").glob("*.glb-*.scn")}
    missing = sorted(set(exported) - imported)
    assert not missing, f"not imported: {missing}\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}"
    return root


@pytest.fixture(scope="session")
def characters(exported):
    return {name: load_character(path) for name, path in exported.items()}


@pytest.fixture(scope="session")
def job(exported, characters):
    """The check's inputs, seeded: cells to sample and views to evaluate per file."""
    rng = np.random.default_rng(SEED)
    files = []
    for name, path in exported.items():
        c = characters[name]
        cells = {0, c.cell_count - 1}
        b = base_cell(c)
        if b is not None:
            cells.add(int(b))
        cells |= set(int(k) for k in rng.choice(c.cell_count, CELLS_PER_FILE, replace=False))
        times = [p.time for p in c.poses]
        span = (c.duration if c.loop else times[-1] - times[0]) or 1.0
        views = []
        for R in random_rotations(rng, RANDOM_VIEWS):
            t = float(rng.uniform(times[0] - span, times[-1] + 2 * span))
            for smooth in (False, True):
                views.append({"matrix": R.tolist(), "time": t, "smooth": smooth})
        for a in FIXED_ANGLES:
            t = float(rng.uniform(times[0] - span, times[-1] + 2 * span))
            for smooth in (False, True):
                views.append({"angles": list(map(float, a)), "time": t, "smooth": smooth})
        files.append({"name": name, "res": f"res://{name}.glb", "path": str(path),
                      "cells": sorted(cells), "views": views})
    matrices = random_rotations(rng, 50)
    poles = [euler_to_matrix_np(y, p, r) for y, p, r in [(30, 90, 20), (-120, -90, 45), (180, 90, 0)]]
    functions = {
        "matrices": [m.tolist() for m in list(matrices) + poles],
        "euler": rng.uniform([-400, -200, -400], [400, 200, 400], (30, 3)).tolist() + [[0, 90, 0], [10, -90, 5]],
        "relative": [[m.T.tolist(), n.T.tolist()] for m, n in zip(random_rotations(rng, 20), random_rotations(rng, 20))],
        "pose_shares": [{"times": times, "loop": loop, "duration": duration, "t": float(t)}
                        for times, loop, duration in [([0.0], False, 0.0), ([0.0, 0.5], True, 1.0),
                                                      ([0.0, 0.5], False, 0.0), ([0.2, 0.5, 0.9], True, 1.5)]
                        for t in list(rng.uniform(-2, 3, 12)) + [0.0, 0.5, 0.9, 1.0, 1.7]],
        "srgb": list(np.linspace(-0.1, 1.1, 25)) + [0.04045, 0.04046],
    }
    # Camera and character placements: the named views, then random ones.
    bases = [dict(eye=eye, up=up, axis=[0, 1, 0], angle=angle, origin=[0, 0, 0], expect=expect)
             for eye, up, angle, expect in NAMED_PLACEMENTS]
    for _ in range(12):
        origin = rng.uniform(-3, 3, 3)
        eye = origin + rng.normal(size=3) * 4
        bases.append(dict(eye=eye.tolist(), up=[0, 1, 0], axis=rng.normal(size=3).tolist(),
                          angle=float(rng.uniform(-180, 180)), origin=origin.tolist(), expect=None))
    return {"files": files, "functions": functions, "bases": bases}


@pytest.fixture(scope="session")
def report(project, job, tmp_path_factory):
    """Run the GDScript check in the engine: {"files": {name: result}, "functions": ...}."""
    work = tmp_path_factory.mktemp("godot3_job")
    job = dict(job, out=str(work / "report.json"))
    (work / "job.json").write_text(json.dumps(job))
    env = {"TOON25D_JOB": str(work / "job.json"), "PATH": "/usr/bin:/bin", "HOME": str(work)}
    p = run_engine(["--path", project, "-s", "res://engine_check.gd"], CHECK_TIMEOUT, env=env, what="engine_check.gd")
    out = work / "report.json"
    assert p.returncode == 0 and out.exists(), f"engine check failed (rc {p.returncode})\n{p.stdout[-6000:]}\n{p.stderr[-6000:]}"
    rep = decode(json.loads(out.read_text()))
    rep["files"] = {f["name"]: f for f in rep["files"]}
    rep["log"] = p.stdout + p.stderr
    # The check also times the shared GDScript logic per file; benchmarks/bench_godot.py asks for it
    # here (timings are the benchmarks' business, not the tests').
    if os.environ.get("TOON25D_GODOT_TIMING"):
        timing = {name: f["timing"] for name, f in rep["files"].items()}
        Path(os.environ["TOON25D_GODOT_TIMING"]).write_text(json.dumps(timing, indent=1))
    return rep


NAMES = [s.name[:-len(".toon.json")] for s in SAMPLES]


@pytest.fixture(params=NAMES)
def name(request):
    return request.param


def file_result(report, name):
    r = report["files"][name]
    assert "error" not in r, f"{name}: the engine check reported: {r['error']}"
    return r


# --- 1. the addon's reader against the reference reader ------------------------------
def test_addon_reads_the_file_tables(report, characters, job, name):
    """gltf_tables.gd, in the engine, reads the same tables as the Python reference."""
    r = file_result(report, name)
    c = characters[name]
    t = r["tables"]
    assert t["part_names"] == [p.name for p in c.parts]
    assert t["target_counts"] == [len(p.targets) for p in c.parts]
    assert t["cell_count"] == c.cell_count
    assert t["roll_baked"] == (c.grid.roll_mode == "baked")
    assert t["pose_times"] == pytest.approx([p.time for p in c.poses], abs=1e-12)
    assert t["loop"] == c.loop and t["duration"] == pytest.approx(c.duration, abs=1e-12)
    assert t["hidden_alpha"] == pytest.approx(c.hidden_alpha, abs=1e-12)
    cells = next(f["cells"] for f in job["files"] if f["name"] == name)
    assert len(t["poses"]) == len(c.poses)
    varied = False
    for p, pose in enumerate(c.poses):
        for j, k in enumerate(cells):
            for i, part in enumerate(t["poses"][p][j]):
                T = len(c.parts[i].targets)
                np.testing.assert_allclose(part["translation"], pose.translation[k, i], rtol=0, atol=TABLE_ATOL)
                np.testing.assert_allclose(part["weights"], pose.weights[k, i, :T], rtol=0, atol=TABLE_ATOL)
                d = wrap_deg(math.degrees(part["roll"] - pose.roll[k, i]))
                assert abs(d) < math.degrees(ROLL_TABLE_ATOL), (name, p, k, i)
                expected = pose.colors[k, i].astype(float) * [1, 1, 1, float(pose.visible[k, i])]
                np.testing.assert_allclose(part["color"], expected, rtol=0, atol=COLOR_TABLE_ATOL)
                varied |= not np.allclose(part["translation"], t["poses"][p][0][i]["translation"])
    assert varied, f"{name}: the sampled cells all hold the same values: the comparison proves nothing"


# --- 2. the imported scene against the file's tables ---------------------------------
def test_godot_import_keeps_the_tables(report, characters, exported, job, name):
    """Godot 3's import of the file, sampled at mid-cells, holds the file's tables."""
    r = file_result(report, name)
    c = characters[name]
    gltf = glb_json(exported[name])
    ext = gltf["extensions"]["TOON25D_view_grid"]
    s = r["scene"]
    for i, part in enumerate(ext["parts"]):
        assert s["blend_shapes"][i] == gltf["meshes"][part["mesh"]]["extras"]["targetNames"], part["name"]
    # Material colors: Godot keeps the linear factor (as sRGB albedo, its material space).
    b = base_cell(c)
    for i, part in enumerate(ext["parts"]):
        factor = gltf["materials"][part["material"]]["pbrMetallicRoughness"]["baseColorFactor"]
        albedo = s["albedo"][i]
        np.testing.assert_allclose(ref_srgb_to_linear(albedo), factor, rtol=0, atol=ALBEDO_LINEAR_ATOL)
        if b is not None:
            np.testing.assert_allclose(albedo, c.poses[0].colors[b, i], rtol=0, atol=ALBEDO_TABLE_ATOL)
    cells = next(f["cells"] for f in job["files"] if f["name"] == name)
    for p, pose in enumerate(c.poses):
        got = s["poses"][p]
        assert not got.get("missing"), f"{name}: Godot has no animation {got['animation']!r}: {s['animations']}"
        assert got["length"] == pytest.approx(c.cell_count * ext["cellDuration"])
        for j, k in enumerate(cells):
            for i, part in enumerate(got["cells"][j]):
                where = f"{name} pose {p} cell {k} part {c.parts[i].name}"
                np.testing.assert_allclose(part["origin"], pose.translation[k, i], rtol=0, atol=NODE_ATOL, err_msg=where)
                np.testing.assert_allclose(part["weights"], pose.weights[k, i, :len(c.parts[i].targets)],
                                           rtol=0, atol=NODE_ATOL, err_msg=where)
                visible = bool(pose.visible[k, i])
                np.testing.assert_allclose(part["scale"], [float(visible)] * 3, rtol=0, atol=NODE_ATOL, err_msg=where)
                if visible:
                    x, y, z, w = part["quat"]
                    assert abs(x) < NODE_ATOL and abs(y) < NODE_ATOL, where
                    d = wrap_deg(math.degrees(2 * math.atan2(z, w) - pose.roll[k, i]))
                    assert abs(d) < NODE_ROLL_ATOL, (where, d)


# --- 3. the view logic against the reference player ----------------------------------
def _compare_view(c, player, v, view, where):
    mode = "smooth" if v["smooth"] else "limited"
    if "matrix" in v:
        ref = player.update_matrix(np.array(v["matrix"]), v["time"], mode)
    else:
        ref = player.update(*v["angles"], v["time"], mode)
    if not v["smooth"] and near_limited_tie(c, ref.yaw, ref.pitch, ref.roll):
        return False
    np.testing.assert_allclose([view["yaw"], view["pitch"], view["roll"]], [ref.yaw, ref.pitch, ref.roll],
                               rtol=0, atol=ANGLE_ATOL, err_msg=where)
    assert view["root_roll"] == pytest.approx(ref.root_roll, abs=ANGLE_ATOL), where
    got_cells = sorted((int(k), w) for k, w in view["cells"])
    ref_cells = sorted((int(k), w) for k, w in ref.cells)
    assert [k for k, _ in got_cells] == [k for k, _ in ref_cells], where
    np.testing.assert_allclose([w for _, w in got_cells], [w for _, w in ref_cells], rtol=0, atol=1e-12, err_msg=where)
    np.testing.assert_allclose([list(s) for s in view["poses"]], [list(s) for s in ref.poses],
                               rtol=0, atol=1e-12, err_msg=where)
    tr = ref.translation
    np.testing.assert_allclose(view["translation"], tr, rtol=0, atol=BLEND_RTOL * max(1.0, np.abs(tr).max()),
                               err_msg=where)
    col = ref.color_srgb
    np.testing.assert_allclose(view["color"], col, rtol=0, atol=BLEND_RTOL, err_msg=where)
    np.testing.assert_allclose(np.array(view["color_linear"]), ref.color_linear, rtol=0, atol=BLEND_RTOL,
                               err_msg=where)
    W = ref.weights
    for i, part in enumerate(c.parts):
        T = len(part.targets)
        np.testing.assert_allclose(view["weights"][i], W[i, :T], rtol=0, atol=BLEND_RTOL * max(1.0, np.abs(W).max()),
                                   err_msg=f"{where} part {part.name}")
        # The roll on the circle: skip parts whose cells' rolls nearly cancel (ill-posed).
        norm = math.hypot(ref.values[i, pt.COS], ref.values[i, pt.SIN])
        if norm > 1e-3:
            d = wrap_deg(view["roll_deg"][i] - ref.part_roll[i])
            assert abs(d) < ROLL_BLEND_ATOL / norm, (where, part.name, d)
        # Visibility: the blended alpha against hiddenAlpha (skip alphas at the threshold).
        if abs(ref.color_srgb[i, 3] - c.hidden_alpha) > 1e-6:
            assert view["visible"][i] == bool(ref.visible[i]), (where, part.name)
    return True


def test_view_table_matches_the_reference(report, characters, job, name):
    """view_table.gd in the engine gives the reference player's frame at random views."""
    r = file_result(report, name)
    c = characters[name]
    player = Player(c)
    views = next(f["views"] for f in job["files"] if f["name"] == name)
    assert len(r["views"]) == len(views)
    compared = 0
    for n, (v, got) in enumerate(zip(views, r["views"])):
        compared += _compare_view(c, player, v, got["view"], f"{name} view {n} ({'smooth' if v['smooth'] else 'limited'})")
    # A tie at a rounding boundary is a 1e-6-degree event: nearly every view is compared.
    assert compared >= len(views) - 2, f"only {compared} of {len(views)} views compared"


def test_applied_view_is_on_the_nodes(report, characters, name):
    """view_apply.gd leaves the computed view on the imported nodes."""
    r = file_result(report, name)
    c = characters[name]
    for n, got in enumerate(r["views"]):
        view, applied = got["view"], got["applied"]
        where = f"{name} view {n}"
        for i, part in enumerate(applied["parts"]):
            np.testing.assert_allclose(part["origin"], view["translation"][i], rtol=0,
                                       atol=NODE_ATOL * max(1.0, np.abs(view["translation"][i]).max()), err_msg=where)
            assert abs(wrap_deg(math.degrees(part["roll"]) - view["roll_deg"][i])) < NODE_ROLL_ATOL, where
            np.testing.assert_allclose(part["scale"], [1, 1, 1], rtol=0, atol=NODE_ATOL, err_msg=where)
            assert part["visible"] == view["visible"][i], where
            np.testing.assert_allclose(part["weights"], view["weights"][i], rtol=0,
                                       atol=NODE_ATOL * max(1.0, np.abs(view["weights"][i]).max()), err_msg=where)
            assert part["albedo"] is not None and part["override"], f"{where}: part {i} has no own material"
            np.testing.assert_allclose(part["albedo"], view["color"][i], rtol=0, atol=NODE_ATOL, err_msg=where)
        expected_root = math.radians(view["root_roll"]) if c.grid.roll_mode == "inPlane" else 0.0
        assert abs(wrap_deg(math.degrees(applied["root_roll"] - expected_root))) < NODE_ROLL_ATOL, where


# --- 4. the helpers ------------------------------------------------------------------
def test_angle_and_time_helpers(report, job):
    """matrix_to_angles, euler_to_matrix, relative_rotation, pose_shares, srgb_to_linear."""
    fn, got = job["functions"], report["functions"]
    for m, a in zip(fn["matrices"], got["matrix_to_angles"]):
        np.testing.assert_allclose(a, ref_matrix_angles(np.array(m)), rtol=0, atol=ANGLE_ATOL)
    for a, m in zip(fn["euler"], got["euler_to_matrix"]):
        np.testing.assert_allclose(m, ref_euler_to_matrix(*a), rtol=0, atol=1e-12)
    for (cam_axes, char_axes), rel in zip(fn["relative"], got["relative_rotation"]):
        # Columns in, rows out: R = C^T M with C, M the bases whose columns are the axes.
        C, M = np.array(cam_axes).T, np.array(char_axes).T
        np.testing.assert_allclose(rel, C.T @ M, rtol=0, atol=1e-12)
    for q, shares in zip(fn["pose_shares"], got["pose_shares"]):
        ref = ref_pose_shares(q["t"], q["times"], q["loop"], q["duration"])
        assert [int(p) for p, _ in shares] == [p for p, _ in ref], q
        np.testing.assert_allclose([u for _, u in shares], [u for _, u in ref], rtol=0, atol=1e-12)
    lin = ref_srgb_to_linear(np.array([[c, 0, 0, 1] for c in fn["srgb"]]))[:, 0]
    np.testing.assert_allclose(got["srgb_to_linear"], lin, rtol=0, atol=1e-15)
    assert len(got["matrix_to_angles"]) == len(fn["matrices"]) and len(got["pose_shares"]) == len(fn["pose_shares"])


def look_at_basis(eye, target, up):
    """Godot's look_at: -Z toward the target, X = up x Z, Y = Z x X (columns)."""
    z = np.asarray(eye, float) - target
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def axis_angle(axis, degrees):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = math.radians(degrees)
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def test_view_rotation_from_engine_nodes(report, job):
    """relative_rotation on real Camera and Spatial nodes gives R = C^T M with the project's conventions (file-format.md 2.1):
    the named views come out where the design says (the camera looks down its -Z, +Y up)."""
    assert len(report["bases"]) == len(job["bases"])
    for case, got in zip(job["bases"], report["bases"]):
        M = axis_angle(case["axis"], case["angle"])
        C = look_at_basis(case["eye"], np.asarray(case["origin"], float), case["up"])
        R = C.T @ M
        # float32 node transforms: the engine's bases are good to ~1e-6
        np.testing.assert_allclose(got["rows"], R, rtol=0, atol=2e-6, err_msg=str(case))
        if case["expect"] is not None:
            # The named view's rotation (at the poles the angles themselves are ill-posed:
            # yaw and roll fold together), and its angles away from the poles.
            np.testing.assert_allclose(euler_to_matrix_np(*got["angles"]), euler_to_matrix_np(*case["expect"]),
                                       rtol=0, atol=1e-5, err_msg=str(case))
            if abs(case["expect"][1]) < 89:
                d = [wrap_deg(a - e) for a, e in zip(got["angles"], case["expect"])]
                assert max(map(abs, d)) < 1e-3, (case, got["angles"])
