"""The Godot addon in Godot 4.6 itself: the official web build in headless Chromium (tests/godot4_web.py).

Every sample is exported (once per session) and goes into a project PCK with the addon and a check
script, which the engine runs:

1. `runtime/godot/tests/engine_check4.gd`: the import extension (GLTFDocument with the addon's
   GLTFDocumentExtension registered) and a `Toon25DCharacter` on the imported scene (NODES
   renderer), the same file loaded at run time with `load_glb(bytes)`, and the GPU renderer, at
   seeded random views in both modes and at every pose time; real `Camera3D` placements
   (`use_camera`, the billboard, the signals); hostile files. Python compares every value with
   the reference player (`toon25d.runtime`), with the Godot 3 tests' tolerances
   (tests/test_godot_engine.py: the same double-precision formulas).
2. `runtime/godot/tests/engine_render4.gd`: pictures drawn by Godot (both renderers) against the
   project's own renderer (`toon25d.runtime.offscreen`) at the same views, in pixels.

Godot 4.6's web build, Node and Chromium are required: missing, the tests fail with what to
install (never a silent skip).
"""
import base64
import concurrent.futures
import io
import json
import math
import multiprocessing
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import godot4_web as gw
from preview_browser import Browser, Missing
from client_cells import client_model
from sample_files import sample_glb, split_glb
from test_godot_engine import (FIXED_ANGLES, NAMED_PLACEMENTS, NODE_ATOL, NODE_ROLL_ATOL, REFINED,
                               REFINED_ANGLES, SAMPLES, _compare_view, export_refined, random_rotations, wrap_deg)
from toon25d.file_format.angles import matrix_angles
from toon25d.runtime.frame_update import Player
from toon25d.runtime.load import load_character

pytestmark = [pytest.mark.slow, pytest.mark.needs_godot, pytest.mark.needs_browser]

SEED = 46
RANDOM_VIEWS = 6  # random rotations per file, each in both modes (the Godot 3 tests cover more)
CHECK_TIMEOUT = 420  # seconds: every sample imported three times and played (about 150 s here)
RENDER_TIMEOUT = 300
FILES_PER_RUN = 2
# ghost (24,624 baked-roll cells): its check takes over 4 minutes in the web build (Godot bakes
# every animation track of three imports; the GDScript GPU table of 590,000 texels). The Godot 3
# tests cover its tables; here it is left out.
TOO_BIG_FOR_THE_WEB_BUILD = {"ghost"}
HOSTILE_PER_RUN = 60
PAIR_VIEWS = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]]  # the chick's front and right side: its eye_l fades
RENDER_FILES = ["chick", "robot", "parade", REFINED, "pebble"]
RENDER_VIEWS = [((0, 0, 0), 0.1, True), ((30, 10, 5), 0.3, True), ((160, 30, 0), 0.6, True),
                ((-100, -20, 0), 0.9, False), ((37.5, 2.5, 20), 0.45, True)]
RENDER_SIZE = (256, 256)
BACKGROUND = (1.0, 0.0, 1.0)  # magenta: in no sample, so the silhouette shows
# A pixel disagrees when a channel differs by more than this (8-bit): rasterization of the same
# edges by two GL implementations (llvmpipe, SwiftShader) differs by whole pixels along edges.
PIXEL_TOLERANCE = 24
# Share of disagreeing pixels allowed: measured at most 0.10% (parade, front) at 256 x 256,
# where a silhouette's edge is about 2% of the pixels; 0.5% fails on any shifted or recolored part.
MAX_DISAGREEING = 0.005
# Camera placements: the character's angles from float32 node transforms (Godot's Basis).
CAMERA_ANGLE_ATOL = 2e-4  # degrees: asin/atan2 of float32 products (1e-7 rad, amplified near the poles)


def engine_or_fail():
    missing = gw.engine_missing()
    if missing:
        pytest.fail(missing)
    try:
        Browser().close()
    except Missing as e:
        pytest.fail(str(e))


@pytest.fixture(scope="session")
def exported4(tmp_path_factory):
    """Every sample exported with the defaults (shared with other modules: sample_files), the
    refined chick and the drawing sample (samples/drawings/pebble.svg): {name: path}."""
    engine_or_fail()
    files = {s.name[:-len(".toon.json")]: Path(sample_glb(s.name[:-len(".toon.json")])) for s in SAMPLES}
    files[REFINED] = export_refined(tmp_path_factory.mktemp("godot4_glb") / f"{REFINED}.glb")
    files["pebble"] = Path(client_model("pebble")[1])  # the SVG sample, imported and exported
    return files


@pytest.fixture(scope="session")
def characters4(exported4):
    return {name: load_character(path) for name, path in exported4.items()}


def hostile_files(data):
    """(name, bytes): the Python loader's corpus of broken files (tests/test_runtime_loader.py),
    made from `data` (a good file's bytes)."""
    from test_runtime_loader import corpus
    doc, bin_chunk = split_glb(data)
    return [(name, broken) for name, broken, _ in corpus((data, doc, bin_chunk))]


@pytest.fixture(scope="session")
def job4(exported4, characters4):
    rng = np.random.default_rng(SEED)
    files = []
    for name, _path in exported4.items():
        if name in TOO_BIG_FOR_THE_WEB_BUILD:
            continue
        c = characters4[name]
        times = [p.time for p in c.poses]
        span = (c.duration if c.loop else times[-1] - times[0]) or 1.0
        views = []
        for R in random_rotations(rng, RANDOM_VIEWS):
            t = float(rng.uniform(times[0] - span, times[-1] + 2 * span))
            views += [{"matrix": R.tolist(), "time": t, "smooth": s} for s in (False, True)]
        for a in FIXED_ANGLES[:6] + (REFINED_ANGLES if name == REFINED else []):
            t = float(rng.uniform(times[0] - span, times[-1] + 2 * span))
            views += [{"angles": list(map(float, a)), "time": t, "smooth": s} for s in (False, True)]
        files.append({"name": name, "res": f"res://{name}.glb", "views": views})
    cameras = [dict(eye=eye, up=up, axis=[0, 1, 0], angle=angle, origin=[0, 0, 0], expect=expect)
               for eye, up, angle, expect in NAMED_PLACEMENTS]
    for _ in range(6):
        origin = rng.uniform(-3, 3, 3)
        eye = origin + rng.normal(size=3) * 4
        cameras.append(dict(eye=eye.tolist(), up=[0, 1, 0], axis=rng.normal(size=3).tolist(),
                            angle=float(rng.uniform(-180, 180)), origin=origin.tolist(), expect=None))
    hostile = hostile_files(exported4["chick"].read_bytes())
    return {"files": files, "cameras": cameras, "camera_file": "res://chick.glb",
            "hostile": [{"name": n, "res": f"res://hostile/{i}.glb"} for i, (n, _) in enumerate(hostile)],
            "_hostile_bytes": [d for _, d in hostile]}


def run_check(job, files):
    extra = {"job.json": json.dumps(job).encode()}
    extra.update(files)
    script = (gw.REPO / "runtime" / "godot" / "tests" / "engine_check4.gd").read_text()
    run = gw.run_project(gw.project_files("engine_check4.gd", script, extra), timeout=CHECK_TIMEOUT)
    assert run.done, f"engine_check4.gd did not finish\n{run.log()}"
    return run


@pytest.fixture(scope="session")
def report4(exported4, job4):
    """The check in several engine runs (one holding everything runs out of the web build's memory,
    measured: aborted after 7 files): the samples two at a time, then the cameras and hostile files."""
    results, runs = [], []
    # Two files a run: each is imported three times, and the web build's memory is fixed.
    for at in range(0, len(job4["files"]), FILES_PER_RUN):
        files = job4["files"][at:at + FILES_PER_RUN]
        run = run_check({"files": files}, {f"{f['name']}.glb": exported4[f["name"]].read_bytes() for f in files})
        results += run.results
        runs.append(run)
    run = run_check({"files": [], "cameras": job4["cameras"], "camera_file": job4["camera_file"],
                     "pair_file": job4["camera_file"], "pair_views": PAIR_VIEWS},
                    {"chick.glb": exported4["chick"].read_bytes()})
    results += run.results
    runs.append(run)
    # The hostile files in runs of HOSTILE_PER_RUN (all 164 in one 62 MB PCK crash the web build at start).
    for at in range(0, len(job4["hostile"]), HOSTILE_PER_RUN):
        cases = job4["hostile"][at:at + HOSTILE_PER_RUN]
        extra = {f"hostile/{at + i}.glb": job4["_hostile_bytes"][at + i] for i in range(len(cases))}
        run = run_check({"files": [], "hostile": cases}, extra)
        results += run.results
        runs.append(run)
    files = {r["name"]: r for r in results if "name" in r}
    for r in results:
        if "view_of" in r:
            got = files[r["view_of"]].setdefault(r["set"], [])
            assert r["i"] == len(got), r
            got.append(r["entry"])
    cameras = [r for r in results if r.get("camera")]
    pair = next((r for r in results if r.get("pair")), None)
    modes = next((r for r in results if r.get("modes")), None)
    hostile = [r for r in results if "hostile" in r]
    return {"files": files, "cameras": cameras, "hostile": hostile, "runs": runs, "pair": pair, "modes": modes}


NAMES = [n for n in (s.name[:-len(".toon.json")] for s in SAMPLES) if n not in TOO_BIG_FOR_THE_WEB_BUILD]
NAMES += [REFINED, "pebble"]


@pytest.fixture(params=NAMES)
def name(request):
    return request.param


def test_pck_round_trip():
    """The PCK writer's layout: header fields, every file back with its MD5 (no engine needed)."""
    files = {"project.godot": b"config_version=5\n", "a/b.gd": b"extends Node\n" * 7, "odd.bin": bytes(range(13))}
    data = gw.write_pck(files)
    assert data[:4] == b"GDPC"
    assert list(np.frombuffer(data[4:24], "<u4")) == [3, 4, 6, 0, 2]
    assert gw.read_pck(data) == files
    corrupt = bytearray(data)
    corrupt[104] ^= 0xFF  # the first file's first byte (after the 104-byte header)
    with pytest.raises(ValueError, match="MD5"):
        gw.read_pck(bytes(corrupt))


def test_freed_characters_do_not_break_later_imports(exported4):
    """Import, play, free, import the next: with both renderers, every step (a regression: the
    extension read freed nodes from GLTFState and the import after a free crashed the engine)."""
    names = ["chick", "cat", "robot", "chick"]
    extra = {"job.json": json.dumps({"files": names}).encode()}
    extra.update({f"{n}.glb": exported4[n].read_bytes() for n in set(names)})
    script = (gw.REPO / "runtime" / "godot" / "tests" / "engine_free4.gd").read_text()
    run = gw.run_project(gw.project_files("engine_free4.gd", script, extra), timeout=CHECK_TIMEOUT)
    assert run.done, run.log()
    steps = [p for p in run.prints if p.startswith(("imported", "freed"))]
    assert steps == [s for r in (1, 0) for n in names for s in (f"imported {n} {r}", f"freed {n}")], steps
    assert not [e for e in run.errors if "slot >= slot_max" in e], "ObjectDB errors: freed objects were read"


def test_the_engine_is_godot_4_6(report4):
    for run in report4["runs"]:
        first = run.prints[0]
        assert first.startswith("Godot Engine v4.6.stable.official"), first
        assert not [e for e in run.errors if e.startswith(("SCRIPT ERROR", "Parse Error"))], run.log()


def test_import_extension_stores_typed_data(report4, name):
    r = report4["files"][name]
    assert r["meta_is_data"], f"{name}: the import extension stored no Toon25DData"
    assert all(p for p in r["part_paths"]), r["part_paths"]


def _views_match(c, job_views, got_views, where):
    player = Player(c)
    assert len(got_views) == len(job_views)
    compared = 0
    for n, (v, got) in enumerate(zip(job_views, got_views)):
        compared += _compare_view(c, player, v, got["view"], f"{where} view {n} ({'smooth' if v['smooth'] else 'limited'})")
    assert compared >= len(job_views) - 2, f"{where}: only {compared} of {len(job_views)} views compared"


def test_node_views_match_the_reference(report4, job4, characters4, name):
    """Toon25DCharacter (NODES, imported scene) computes the reference player's frame."""
    views = next(f["views"] for f in job4["files"] if f["name"] == name)
    _views_match(characters4[name], views, report4["files"][name]["views"], name)


def test_gpu_renderer_plays_and_computes_the_same_views(report4, job4, characters4, name):
    r = report4["files"][name]
    assert r["gpu_renderer"] == 0, f"{name}: the GPU renderer fell back to NODES"
    assert r["nodes_renderer"] == 1
    views = next(f["views"] for f in job4["files"] if f["name"] == name)
    _views_match(characters4[name], views, r["gpu_views"], f"{name} (GPU node)")


def _nodes_hold(c, got_views, where):
    for n, got in enumerate(got_views):
        view, applied = got["view"], got["applied"]
        for i, part in enumerate(applied["parts"]):
            w = f"{where} view {n} part {c.parts[i].name}"
            np.testing.assert_allclose(part["origin"], view["translation"][i], rtol=0,
                                       atol=NODE_ATOL * max(1.0, np.abs(view["translation"][i]).max()), err_msg=w)
            assert abs(wrap_deg(math.degrees(part["roll"]) - view["roll_deg"][i])) < NODE_ROLL_ATOL, w
            assert part["visible"] == view["visible"][i], w
            np.testing.assert_allclose(part["weights"], view["weights"][i], rtol=0,
                                       atol=NODE_ATOL * max(1.0, np.abs(view["weights"][i]).max()), err_msg=w)
            assert part.get("override"), f"{w}: no material of its own"
            np.testing.assert_allclose(part["albedo"], view["color"][i], rtol=0, atol=NODE_ATOL, err_msg=w)
        expected_root = math.radians(view["root_roll"]) if c.grid.roll_mode == "inPlane" else 0.0
        assert abs(wrap_deg(math.degrees(applied["root_roll"] - expected_root))) < NODE_ROLL_ATOL, where


def test_applied_views_are_on_the_nodes(report4, characters4, name):
    _nodes_hold(characters4[name], report4["files"][name]["views"], name)


def test_run_time_loading_plays_like_the_import(report4, characters4, name):
    """load_glb(bytes): no editor import, the same views, on nodes generated at run time."""
    r = report4["files"][name]
    assert r["load_glb"] == 0
    assert [v["view"] for v in r["loaded_views"]] == [v["view"] for v in r["views"]]
    _nodes_hold(characters4[name], r["loaded_views"], f"{name} (load_glb)")


def test_camera_placements(report4, job4):
    """A real Camera3D and a placed, turned character: the node's angles are those of C^T M, the
    billboard takes the camera's axes, and both signals fire once per update, with both renderers."""
    assert len(report4["cameras"]) == len(job4["cameras"])
    for pl, got in zip(job4["cameras"], report4["cameras"]):
        for key in ("gpu", "nodes"):
            g = got[key]
            C = np.array(g["camera_basis"]).T
            M = np.array(g["node_basis"]).T
            ref = matrix_angles(C.T @ M)
            np.testing.assert_allclose(g["angles"], ref, rtol=0, atol=CAMERA_ANGLE_ATOL, err_msg=f"{pl} {key}")
            if pl["expect"] is not None:
                d = [wrap_deg(a - b) for a, b in zip(g["angles"], pl["expect"])]
                if abs(pl["expect"][1]) == 90:
                    d[0] = d[2] = 0.0  # at the poles yaw and roll trade off (the check above holds them)
                np.testing.assert_allclose(d, 0, atol=1e-3, err_msg=f"{pl} {key}")
            np.testing.assert_allclose(np.array(g["billboard_basis"]), np.array(g["camera_basis"]), atol=1e-5,
                                       err_msg=f"{pl} {key}: the billboard")
            assert g["signals"] == [1, 1], (pl, key, g["signals"])
        assert got["gpu"]["renderer"] == 0 and got["nodes"]["renderer"] == 1


def test_two_instances_show_their_own_colors(report4):
    """Two instances of one character at two views: each has its own materials, holding its own
    view's colors (NODES) or its own view (GPU)."""
    pair = report4["pair"]
    assert pair is not None
    a, b = pair["nodes"]
    assert not set(a["material_ids"]) & set(b["material_ids"]), "the instances share materials"
    for inst in (a, b):
        np.testing.assert_allclose(inst["albedo"], inst["computed"], rtol=0, atol=NODE_ATOL)
    assert not np.allclose(a["albedo"], b["albedo"], atol=1e-3), "the two views have the same colors"
    ga, gb = pair["gpu"]
    assert not {m["id"] for m in ga["materials"]} & {m["id"] for m in gb["materials"]}
    for inst, view in zip((ga, gb), PAIR_VIEWS):
        for m in inst["materials"]:
            np.testing.assert_allclose(m["view"][:3], view, rtol=0, atol=1e-4)  # float32 uniforms
    assert not np.allclose(ga["computed"], gb["computed"], atol=1e-3)


def test_update_modes(report4):
    """PROCESS and PHYSICS advance the pose time and update by themselves; MANUAL waits for
    advance(); pose_playing off keeps the time while updating."""
    m = report4["modes"]
    assert m is not None
    for mode in ("process", "physics"):
        assert m[mode]["pose_time"] > 0 and m[mode]["updates"] >= 2, (mode, m[mode])
        assert m[mode]["after_advance"] == pytest.approx(m[mode]["pose_time"] + 0.25)
    assert m["manual"] == {"pose_time": 0.0, "updates": 0, "after_advance": 0.25}, m["manual"]
    assert m["paused"]["pose_time"] == 0.0 and m["paused"]["updates"] >= 2, m["paused"]
    assert m["paused"]["after_advance"] == 0.0


# What the GDScript reader must refuse (the corpus's names): what it needs to play, the container,
# the JSON, the extension's grid, tables and played fields, the node tree, the meshes. Metadata it does not read ('generator',
# 'fidelity', ...) the Python loader checks for tools; the GDScript reader accepts such files.
MUST_REFUSE = ("truncated", "bad magic", "JSON chunk length", "JSON not JSON", "JSON a list", "JSON NaN",
               "JSON nested", "no extension", "extension version 2", "cell count mismatch", "axis values: one too",
               "axis values: not increasing", "axis values: repeated", "axis values: a coarse node missing",
               "index out of range", "attributes without POSITION", "missing channel", "accessor count 2^",
               "GLB version 1", "absurd buffer", "glTF 3", "required extension",
               "yaw axis that does not wrap", "unknown roll mode", "extension axes.roll.wrap",
               "extension cellDuration", "extension hiddenAlpha", "extension poses = []", "extension loop",
               "extension duration", "a child listed twice", "LINEAR sampler", "camera with a cycle", "NaN vertex")
MUST_REFUSE_EXACTLY = {"trailing bytes"}  # (not "trailing bytes inside the length": the JSON still parses)


def test_hostile_files_are_refused_without_crashing(report4, job4):
    got = report4["hostile"]
    assert len(got) == len(job4["hostile"]), "the engine stopped in the middle of the hostile files"
    refused = [g for g in got if g["refused"]]
    for g in got:
        assert g["refused"] == (g["load_glb"] != 0), g
        if g["refused"]:
            assert g["message"] and "\n" not in g["message"], g
            assert not g["ready"], g
        else:
            assert g["ready"], g
    names = [g["hostile"] for g in refused]
    print(f"the GDScript reader refuses {len(refused)} of {len(got)} files the Python loader refuses")
    for g in got:
        if g["hostile"].startswith(MUST_REFUSE) or g["hostile"] in MUST_REFUSE_EXACTLY:
            assert g["refused"], f"{g['hostile']}: accepted by the GDScript reader"
    assert names, "nothing refused"


# --- pixels ---------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def renders4(exported4, characters4):
    files = []
    for name in RENDER_FILES:
        c = characters4[name]
        files.append({"name": name, "res": f"res://{name}.glb", "renderers": [0, 1], "center": [0.0, 0.0],
                      "half": 0.7 * c.height,
                      "views": [{"angles": list(a), "time": t, "smooth": s} for a, t, s in RENDER_VIEWS]})
    # One file a run (a second import after a character was freed crashed the web build, measured).
    images, info, n = {}, {}, 0
    script = (gw.REPO / "runtime" / "godot" / "tests" / "engine_render4.gd").read_text()
    for f in files:
        job = {"size": list(RENDER_SIZE), "background": list(BACKGROUND), "files": [f]}
        extra = {"job.json": json.dumps(job).encode(), f"{f['name']}.glb": exported4[f["name"]].read_bytes()}
        run = gw.run_project(gw.project_files("engine_render4.gd", script, extra), timeout=RENDER_TIMEOUT)
        assert run.done, run.log()
        for line in run.prints:
            if line.startswith("TOON25D_PNG "):
                _, shot, b64 = line.split(" ", 2)
                images[n + int(shot)] = np.asarray(Image.open(io.BytesIO(base64.b64decode(b64))).convert("RGB"))
        info.update({n + i["shot"]: i for i in run.results})
        n += len(f["renderers"]) * len(f["views"])
    shots = [(f["name"], r, v) for f in files for r in f["renderers"] for v in f["views"]]
    return {"shots": shots, "images": images, "info": info, "files": files}


def own_renders(shots):
    """The project's own pictures of `shots` ([(glb path, view, half)]), as (h, w, 3) uint8 arrays.

    Drawn in a spawned process: a GL context (Mesa's llvmpipe) maps gigabytes of address space
    that would stay in this one, and later tests fork children under an address-space limit
    (tests/test_hardening_svg.py)."""
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        return pool.submit(_draw_shots, shots).result(timeout=600)


def _draw_shots(shots):
    from toon25d.runtime.offscreen import Offscreen
    from toon25d.runtime.view_camera import ViewCamera
    out = []
    for path, view, half in shots:
        c = load_character(path)
        off = Offscreen(c, RENDER_SIZE, samples=0)
        try:
            off.set_camera(ViewCamera(c, RENDER_SIZE, frame=(np.zeros(2), half)))
            frame = Player(c).update(*view["angles"], view["time"], "smooth" if view["smooth"] else "limited")
            out.append(np.asarray(off.image(frame, background=(*BACKGROUND, 1.0)).convert("RGB")))
        finally:
            off.release()
    return out


def disagreeing(a, b):
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > PIXEL_TOLERANCE).mean())


@pytest.mark.parametrize("renderer", [0, 1], ids=["gpu", "nodes"])
def test_godot_draws_what_the_player_draws(renders4, exported4, renderer, tmp_path):
    """Godot's own pictures (silhouette and interior colors) against the project's renderer."""
    worst = 0.0
    mine = [(n, name, view) for n, (name, r, view) in enumerate(renders4["shots"]) if r == renderer]
    halves = {f["name"]: f["half"] for f in renders4["files"]}
    refs = own_renders([(str(exported4[name]), view, halves[name]) for _, name, view in mine])
    for (n, name, view), ref in zip(mine, refs):
        assert renders4["info"][n]["renderer"] == renderer, (name, renders4["info"][n])
        got = renders4["images"][n]
        share = disagreeing(got, ref)
        worst = max(worst, share)
        if share > MAX_DISAGREEING:
            Image.fromarray(np.concatenate([got, ref], axis=1)).save(tmp_path / f"{name}_{n}.png")
        assert share <= MAX_DISAGREEING, f"{name} {view}: {share:.3%} of the pixels disagree (see {tmp_path})"
        # Not the background alone: the character is there.
        assert (np.abs(got.astype(int) - np.array(BACKGROUND) * 255).max(axis=2) > PIXEL_TOLERANCE).mean() > 0.05
    print(f"renderer {renderer}: at most {worst:.3%} of the pixels disagree")


# --- the engine's own animations -------------------------------------------------------------
ANIM_FILES = ["chick", "robot"]  # one pose; two poses (view_grid:left_step is view_grid_left_step in Godot 4)
ANIM_CELLS = 12
# Degrees: Godot's glTF import turns rotations within about 4e-7 rad of identity into the identity
# (measured: a roll of -3.8e-7 rad came back 0), more than a float32 round trip (NODE_ROLL_ATOL).
ANIM_ROLL_ATOL = 1e-4


def godot_animation_name(name):
    """Godot 4's name for a glTF animation: ``: . @ / " %`` become ``_`` (Godot 3 dropped them;
    docs/godot.md)."""
    return "".join("_" if ch in ':.@/"%' else ch for ch in name)


def test_engine_animations_hold_the_tables_at_mid_cell(exported4, characters4):
    """The "simplest player": Godot 4.6's own import, its AnimationPlayer sought to the middle of
    cells, leaves every part node on the file's tables (translation, roll, visibility, weights)."""
    rng = np.random.default_rng(SEED + 1)
    files = []
    for name in ANIM_FILES:
        c = characters4[name]
        gltf = split_glb(exported4[name].read_bytes())[0]
        ext = gltf["extensions"]["TOON25D_view_grid"]
        anims = [godot_animation_name(gltf["animations"][p["animation"]]["name"]) for p in ext["poses"]]
        cells = sorted({0, c.cell_count - 1} | set(int(k) for k in rng.choice(c.cell_count, ANIM_CELLS, replace=False)))
        files.append({"name": name, "res": f"res://{name}.glb", "animations": anims,
                      "cell_duration": ext["cellDuration"], "cells": cells})
    extra = {"job.json": json.dumps({"files": files}).encode()}
    extra.update({f"{n}.glb": exported4[n].read_bytes() for n in ANIM_FILES})
    script = (gw.REPO / "runtime" / "godot" / "tests" / "engine_anim4.gd").read_text()
    run = gw.run_project(gw.project_files("engine_anim4.gd", script, extra), timeout=CHECK_TIMEOUT)
    assert run.done, run.log()
    names = {r["animations_of"]: r["names"] for r in run.results if "animations_of" in r}
    got = [r for r in run.results if "anim_of" in r]
    for f in files:
        assert set(f["animations"]) <= set(names[f["name"]]), (f["animations"], names[f["name"]])
        assert len([g for g in got if g["anim_of"] == f["name"]]) == len(f["animations"]) * len(f["cells"])
    for g in got:
        c = characters4[g["anim_of"]]
        pose = c.poses[int(g["pose"])]
        k = int(g["cell"])
        for i, part in enumerate(g["parts"]):
            where = f"{g['anim_of']} pose {g['pose']} cell {k} part {c.parts[i].name}"
            visible = bool(pose.visible[k, i])
            np.testing.assert_allclose(part["scale"], [float(visible)] * 3, rtol=0, atol=NODE_ATOL, err_msg=where)
            if not visible:
                continue  # a hidden part's other tracks hold whatever the file keeps there
            np.testing.assert_allclose(part["origin"], pose.translation[k, i], rtol=0, atol=NODE_ATOL, err_msg=where)
            np.testing.assert_allclose(part["weights"], pose.weights[k, i, :len(c.parts[i].targets)],
                                       rtol=0, atol=NODE_ATOL, err_msg=where)
            x, y, z, w = part["quat"]
            assert abs(x) < NODE_ATOL and abs(y) < NODE_ATOL, where
            assert abs(wrap_deg(math.degrees(2 * math.atan2(z, w) - pose.roll[k, i]))) < ANIM_ROLL_ATOL, where
