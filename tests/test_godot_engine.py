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
`load_character` reads the file, `Player` computes a frame) and numpy. Besides the
samples, one refined file (`REFINED`: the chick with extra grid nodes on both axes,
docs/file-format.md's "values") goes through all of it; and hand-built axes
(`HAND_AXES`, shared with test_preview_page.py) check the addon's axis lookups
against the format's rules analytically (`check_axis_lookups`).

What Godot 3 cannot show (so the Godot 4 node is checked by gdparse/gdlint only, in
test_godot_addon.py): KHR_materials_unlit, the root extension and KHR_animation_pointer
are ignored by its importer; GLTFDocumentExtension does not exist there.
"""
import copy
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

from toon25d.file_format import part_table as pt
from toon25d.file_format.angles import euler_to_matrix as ref_euler_to_matrix
from toon25d.file_format.angles import matrix_angles as ref_matrix_angles
from toon25d.file_format.srgb import srgb_to_linear as ref_srgb_to_linear
from toon25d.runtime.frame_update import Player
from toon25d.runtime.load import load_character
from toon25d.file_format.pose_timeline import pose_shares as ref_pose_shares

GODOT3 = shutil.which("godot3-server")
pytestmark = [pytest.mark.slow, pytest.mark.needs_godot]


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
# The refined file: a sample exported with extra grid nodes (the automatic refinement off, so that
# the nodes are these): yaw 35 and 42.5 (between 30 and 50) and -125, pitch -45 and 5.
REFINED = "chick_refined"
REFINED_SOURCE = REPO / "samples" / "chick.toon.json"
REFINED_EXTRA = {"extra_yaw": (35.0, 42.5, -125.0), "extra_pitch": (-45.0, 5.0)}
# Views of the refined file inside its refined intervals (and on an extra node), besides FIXED_ANGLES.
REFINED_ANGLES = [(37.5, 2.5, 0), (41, -44, 0), (-127, 7, 0), (44, 3, 20), (42.5, 2, 0), (-122.5, -47.5, -10)]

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


def export_refined(out):
    """`REFINED_SOURCE` exported to `out` with the `REFINED_EXTRA` grid nodes: a file whose yaw and
    pitch axes carry "values"."""
    from toon25d.exporter import ExportOptions, export_model
    from toon25d.exporter.bake import BakeOptions
    from toon25d.exporter.grid_refine import RefineOptions
    from toon25d.exporter.view_grid import GridOptions

    options = ExportOptions(bake=BakeOptions(grid=GridOptions(**REFINED_EXTRA), refine=RefineOptions(enabled=False)))
    export_model(str(REFINED_SOURCE), str(out), options)
    axes = glb_json(out)["extensions"]["TOON25D_view_grid"]["axes"]
    assert "values" in axes["yaw"] and "values" in axes["pitch"], axes
    return out


def near_limited_tie(character, yaw, pitch, roll):
    """Whether a canonical angle is within 1e-6 degrees of a limited-mode rounding boundary
    (where the last bit of a double decides the cell: such views are not compared). Limited
    mode snaps to the coarse nodes start + m * step on a refined axis too, so the boundaries
    are the coarse step's either way."""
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
    files[REFINED] = export_refined(out / f"{REFINED}.glb")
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
        for a in FIXED_ANGLES + (REFINED_ANGLES if name == REFINED else []):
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


NAMES = [s.name[:-len(".toon.json")] for s in SAMPLES] + [REFINED]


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


# --- 5. refined axes, built by hand ---------------------------------------------------
def _nodes(start, step, n, *extra):
    return sorted([start + m * step for m in range(n)] + list(extra))


# Axis objects as a file holds them (`extensions.TOON25D_view_grid.axes.<name>`): refined ones (extra
# nodes inside coarse intervals, in the wrap interval, next to both ends of a clamped axis) and
# uniform ones (the arithmetic path, unchanged). test_preview_page.py plays them in the web player.
HAND_AXES = {
    "yaw": {"start": -180.0, "step": 10.0, "count": 39, "wrap": True,
            "values": _nodes(-180.0, 10.0, 36, 35.0, 42.5, -125.0)},
    "yaw, nodes in the wrap interval": {"start": -180.0, "step": 30.0, "count": 14, "wrap": True,
                                        "values": _nodes(-180.0, 30.0, 12, 155.0, 172.5)},
    "pitch": {"start": -90.0, "step": 10.0, "count": 21, "wrap": False, "values": _nodes(-90.0, 10.0, 19, -45.0, 5.0)},
    "pitch, refined at both ends": {"start": -90.0, "step": 15.0, "count": 15, "wrap": False,
                                    "values": _nodes(-90.0, 15.0, 13, -88.75, 87.5)},
    "roll": {"start": -180.0, "step": 45.0, "count": 9, "wrap": True, "values": _nodes(-180.0, 45.0, 8, -157.5)},
    "uniform yaw": {"start": -180.0, "step": 10.0, "count": 36, "wrap": True},
    "uniform pitch": {"start": -90.0, "step": 10.0, "count": 19, "wrap": False},
}


def _broken(name, **change):
    ax = copy.deepcopy(HAND_AXES[name])
    ax.update(change)
    return ax


_YAW = HAND_AXES["yaw"]["values"]
_PITCH = HAND_AXES["pitch"]["values"]
# Axes that break one of the format's rules for "values" (a reader refuses them).
BROKEN_AXES = {
    "fewer values than count": _broken("yaw", values=_YAW[:-1]),
    "values[0] is not start": _broken("yaw", values=[-179.0] + _YAW[1:]),
    "not increasing": _broken("yaw", values=_YAW[:5] + [_YAW[6], _YAW[5]] + _YAW[7:]),
    "a repeated value": _broken("pitch", values=_PITCH[:3] + [_PITCH[2]] + _PITCH[4:]),
    "a coarse node missing": _broken("yaw", values=[41.0 if v == 40.0 else v for v in _YAW]),
    "wrap: a value at start + 360": _broken("yaw", count=40, values=_YAW + [180.0]),
    "clamped: the last value off the coarse nodes": _broken("pitch", count=22, values=_PITCH + [93.0]),
}


def axis_values(axis):
    """The cells' angles of an axis object (its "values", or start + i * step)."""
    if "values" in axis:
        return [float(v) for v in axis["values"]]
    return [axis["start"] + i * axis["step"] for i in range(axis["count"])]


def axis_probes(axis, seed):
    """[(angle, expected)] for an axis: expected is ("node", i) at a cell's angle (also 360 away on a
    wrapping axis), ("between", i0, i1, u) at u of the way from cell i0 to the next (on a wrapping axis
    the last interval ends at start + 360, cell 0), ("end", i) beyond a clamped axis's ends, or None
    (a random angle, checked by its bracket only)."""
    values, start, n = axis_values(axis), axis["start"], axis["count"]
    out = []
    for i, v in enumerate(values):
        out.append((v, ("node", i)))
        if axis["wrap"]:
            out += [(v + 360.0, ("node", i)), (v - 360.0, ("node", i)), (v + 720.0, ("node", i))]
    uppers = values[1:] + ([start + 360.0] if axis["wrap"] else [])
    for i, (lo, hi) in enumerate(zip(values, uppers)):
        for u in (0.25, 0.5, 0.75, 1e-9):
            out.append((lo + u * (hi - lo), ("between", i, (i + 1) % n, u)))
    if not axis["wrap"]:
        out += [(values[0] - 0.5, ("end", 0)), (values[0] - 200.0, ("end", 0)),
                (values[-1] + 0.5, ("end", n - 1)), (values[-1] + 200.0, ("end", n - 1))]
    rng = np.random.default_rng(seed)
    out += [(float(a), None) for a in rng.uniform(-400.0, 400.0, 40)]
    return out


def check_axis_lookups(axis, probes, nearest, neighbours, cell_values, where):
    """A runtime's lookups on one axis against the format's rules (docs/file-format.md 2; the
    "Lookups" of the refined-axis change): `nearest` (limited: one index per probe), `neighbours`
    (smooth: [[i0, w0], [i1, w1]] per probe) and `cell_values` (the angle of each cell)."""
    values, start, step, n = axis_values(axis), axis["start"], axis["step"], axis["count"]
    assert len(cell_values) == n, where
    np.testing.assert_array_equal(cell_values, values, err_msg=where)
    coarse_count = round(360.0 / step) if axis["wrap"] else round((values[-1] - start) / step) + 1
    for (angle, expected), k, pair in zip(probes, nearest, neighbours, strict=True):
        at = f"{where} at {angle!r}"
        # Limited: the nearest coarse node start + m * step (ties up), never an extra node.
        m = math.floor((angle - start) / step + 0.5)
        m = m % coarse_count if axis["wrap"] else min(max(m, 0), coarse_count - 1)
        assert 0 <= k < n and abs(values[k] - (start + m * step)) <= 1e-6, (at, k, m)
        # Smooth: the two cells around the angle, linear between their angles.
        (i0, w0), (i1, w1) = [(int(i), float(w)) for i, w in pair]
        assert 0 <= i0 < n and 0 <= i1 < n and 0.0 <= w1 <= 1.0 and abs(w0 + w1 - 1.0) <= 1e-12, (at, pair)
        if expected is not None and expected[0] == "node":
            assert (i0, w0) == (expected[1], 1.0), (at, pair)  # on a node: that cell alone, exactly
            continue
        if expected is not None and expected[0] == "end":
            assert (i0, w0, i1, w1) == (expected[1], 1.0, expected[1], 0.0), (at, pair)
            continue
        if expected is not None:
            _, e0, e1, u = expected
            assert (i0, i1) == (e0, e1), (at, pair)
            assert abs(w1 - u) <= 1e-9, (at, pair, u)
            continue
        if not axis["wrap"] and (angle <= values[0] or angle >= values[-1]):
            edge = 0 if angle <= values[0] else n - 1
            assert (i0, w0, i1, w1) == (edge, 1.0, edge, 0.0), (at, pair)
            continue
        a = start + (angle - start) % 360.0 if axis["wrap"] else angle
        lo = values[i0]
        hi = values[i0 + 1] if i0 + 1 < n else start + 360.0
        assert i1 == (i0 + 1) % n and lo <= a < hi, (at, pair)
        assert abs(w1 - (a - lo) / (hi - lo)) <= 1e-12, (at, pair)


@pytest.fixture(scope="session")
def axis_report(tmp_path_factory):
    """The addon's axis_of / axis_value / axis_nearest / axis_neighbours on `HAND_AXES` and
    `BROKEN_AXES`, in the engine: {name: result}."""
    root = tmp_path_factory.mktemp("godot3_axes")
    (root / "project.godot").write_text('config_version=4\n\n[application]\n\nconfig/name="toon25d axes"\n')
    (root / "addons" / "toon25d").mkdir(parents=True)
    for name in PORTABLE:
        shutil.copy(ADDON / name, root / "addons" / "toon25d" / name)
    shutil.copy(ENGINE_CHECK, root / "engine_check.gd")
    cases = {**HAND_AXES, **BROKEN_AXES}
    probes = {name: axis_probes(ax, seed=k) for k, (name, ax) in enumerate(HAND_AXES.items())}
    job = {"out": str(root / "report.json"), "files": [],
           "axes": [{"axis": ax, "angles": [a for a, _ in probes.get(name, [])]} for name, ax in cases.items()]}
    (root / "job.json").write_text(json.dumps(job))
    env = {"TOON25D_JOB": str(root / "job.json"), "PATH": "/usr/bin:/bin", "HOME": str(root)}
    p = run_engine(["--path", root, "-s", "res://engine_check.gd"], 120, env=env, what="engine_check.gd (axes)")
    out = root / "report.json"
    assert p.returncode == 0 and out.exists(), \
        f"axis check failed (rc {p.returncode})\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}"
    return {name: r for name, r in zip(cases, decode(json.loads(out.read_text()))["axes"])}, probes


def test_refined_axis_lookups_follow_the_format(axis_report):
    """view_table.gd's lookups on hand-built axes: limited snaps to coarse nodes only; smooth weighs
    1 on a node, linearly inside an interval, and across the wrap interval (last value to start + 360)."""
    report, probes = axis_report
    for name, axis in HAND_AXES.items():
        r = report[name]
        assert "error" not in r, f"{name}: {r['error']}"
        check_axis_lookups(axis, probes[name], r["nearest"], r["neighbours"], r["values"], f"Godot, {name}")


def test_refined_axis_rules_refuse_broken_values(axis_report):
    """gltf_tables.gd refuses an axis whose "values" break a rule of the format."""
    report, _ = axis_report
    for name in BROKEN_AXES:
        assert "error" in report[name], f"{name}: accepted: {report[name]}"
