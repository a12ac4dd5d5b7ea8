"""Per-vertex colors (glTF ``COLOR_0``) in Godot 4.6 (the official web build in headless Chromium,
tests/godot4_web.py), with both renderers of the addon.

The file is tests/test_vertex_colors_clients.py's ramp file (the chick with two ramp parts); the
plain chick is its twin without COLOR_0. One engine run (runtime/godot/tests/engine_colors4.gd)
imports each file for each renderer, reports what each part has (NODES: the imported mesh's colors
and its material copy's vertex_color_use_as_albedo; GPU: Toon25DData's colors and the GPU mesh's
color array) and draws it at `VIEWS`. The pictures are compared with the CPU expectation of
`expected_pixels` (every pixel well inside a ramp part, so the ramp's ends and middle among them)
and, away from the ramp parts, with the plain file's pictures; the plain file's pictures with the
project's own renderer, as tests/test_godot4_engine.py does.
"""
import base64
import io
import json

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

import godot4_web as gw
from sample_files import sample_glb
from test_godot4_engine import BACKGROUND, MAX_DISAGREEING, disagreeing, engine_or_fail, own_renders
from test_vertex_colors_clients import (EDGE_MARGIN, SAMPLE, broken_color_files, check_picture, expected_pixels,
                                        linear_to_srgb, ramp_sample)
from toon25d.runtime import Player, load_character
from toon25d.runtime.view_camera import ViewCamera

pytestmark = [pytest.mark.slow, pytest.mark.needs_godot, pytest.mark.needs_browser]

SIZE = (256, 256)
# The square drawn, in heights of the character from its center: closer than the chick's whole
# figure, so that the small beak has enough inside pixels to span most of its ramp.
HALF_HEIGHTS = 0.5
# (yaw, pitch, roll), pose time, smooth: the front (a key view), an oblique view between cells,
# and a limited-mode view from the other side.
VIEWS = [((0, 0, 0), 0.0, True), ((35, 10, 0), 0.0, True), ((-60, 15, 0), 0.0, False)]
RENDERERS = {0: "gpu", 1: "nodes"}
TIMEOUT = 240  # seconds: two files, two renderers each (about 40 s here)
# 8-bit levels: Godot keeps vertex colors at 8 bits a channel (the GPU renderer in sRGB, its
# import in linear), so a linear ramp there rounds to a level or two more than a float one.
GODOT_PIXEL_LEVELS = 6
# Godot's import keeps COLOR_0 in 8 bits (truncated: up to 1/255 low, linear), and the binding's
# sRGB copy is 8 bits again: the first error grows by the sRGB slope at the ramps' darkest channel
# (1.7 at 0.1 linear), the second adds half a level.
MESH_COLOR_ATOL = 2.5 / 255


@pytest.fixture(scope="module")
def godot_run():
    engine_or_fail()
    ramp_path, colors = ramp_sample()
    c = load_character(ramp_path)
    half = HALF_HEIGHTS * c.height
    files = []
    extra = {}
    for name, path in (("ramps", ramp_path), ("plain", sample_glb(SAMPLE))):
        files.append({"name": name, "res": f"res://{name}.glb", "renderers": list(RENDERERS), "center": [0.0, 0.0],
                      "half": half, "views": [{"angles": list(a), "time": t, "smooth": s} for a, t, s in VIEWS]})
        extra[f"{name}.glb"] = open(path, "rb").read()
    broken = broken_color_files(ramp_path)
    for k, (_name, data) in enumerate(broken):
        extra[f"broken/{k}.glb"] = data
    extra["job.json"] = json.dumps({"size": list(SIZE), "background": list(BACKGROUND), "files": files,
                                    "broken": [{"name": n, "res": f"res://broken/{k}.glb"}
                                               for k, (n, _) in enumerate(broken)]}).encode()
    script = (gw.REPO / "runtime" / "godot" / "tests" / "engine_colors4.gd").read_text()
    run = gw.run_project(gw.project_files("engine_colors4.gd", script, extra), timeout=TIMEOUT)
    assert run.done, run.log()
    assert not run.script_errors(), run.log()
    images = {}
    for line in run.prints:
        if line.startswith("TOON25D_PNG "):
            _, shot, b64 = line.split(" ", 2)
            images[int(shot)] = np.asarray(Image.open(io.BytesIO(base64.b64decode(b64))).convert("RGB"))
    shots = {}
    n = 0
    for f in files:
        for r in f["renderers"]:
            for v in range(len(VIEWS)):
                shots[(f["name"], r, v)] = images[n]
                n += 1
    reports = {(r["parts_of"], r["renderer"]): r for r in run.results if "parts_of" in r}
    refusals = {r["broken"]: r["message"] for r in run.results if "broken" in r}
    assert list(refusals) == [n for n, _ in broken], refusals
    return {"character": c, "colors": colors, "half": half, "shots": shots, "reports": reports, "refusals": refusals,
            "paths": {"ramps": ramp_path, "plain": sample_glb(SAMPLE)}}


def test_godot_parts_carry_their_vertex_colors(godot_run):
    """NODES: Godot's import gives a ramp part's mesh its COLOR_0 and its material (the node's own
    copy) vertex_color_use_as_albedo, and the addon's binding turns the colors to sRGB; GPU: the addon's data marks
    those parts and the GPU mesh has a color per vertex. Parts without COLOR_0, and the plain file, have neither."""
    c, colors = godot_run["character"], godot_run["colors"]
    for name in ("ramps", "plain"):
        nodes = godot_run["reports"][(name, 1)]["parts"]
        gpu = godot_run["reports"][(name, 0)]
        for i, part in enumerate(c.parts):
            ramped = name == "ramps" and i in colors
            where = f"{name} part {part.name}"
            assert nodes[i]["own_material"], where
            assert nodes[i]["vertex_color_albedo"] == ramped, where
            assert (nodes[i]["mesh_colors"] is not None) == ramped, where
            assert gpu["parts"][i]["data_colors"] == ramped, where
            if ramped:
                # The node's mesh holds the ramp in sRGB, its material says so (view_apply.gd's
                # srgb_colors_mesh): the ends of its color array are among the ramp's colors.
                assert nodes[i]["vertex_color_is_srgb"], where
                rgba = np.ones((len(colors[i]), 4))
                rgba[:, :colors[i].shape[1]] = colors[i]
                rgba[:, :3] = linear_to_srgb(rgba[:, :3])
                for got in nodes[i]["mesh_colors"]:
                    assert np.abs(rgba - np.array(got)).max(axis=1).min() <= MESH_COLOR_ATOL, (where, got)
        assert gpu["gpu_mesh_colors"] == gpu["gpu_mesh_vertices"], name


@pytest.mark.parametrize("renderer", list(RENDERERS), ids=list(RENDERERS.values()))
def test_godot_draws_the_ramps(godot_run, renderer):
    """At every pixel well inside a ramp part (its ramp's ends and middle among them), Godot shows
    the table's color times the vertex colors within GODOT_PIXEL_LEVELS; away from the ramp
    parts, exactly what it shows for the plain file."""
    c, colors = godot_run["character"], godot_run["colors"]
    camera = ViewCamera(c, SIZE, frame=(np.zeros(2), godot_run["half"]))
    player = Player(c)
    worst = 0.0
    for v, (angles, t, smooth) in enumerate(VIEWS):
        where = f"Godot {RENDERERS[renderer]} at {angles} {'smooth' if smooth else 'limited'}"
        img = godot_run["shots"][("ramps", renderer, v)]
        plain = godot_run["shots"][("plain", renderer, v)]
        expect, covered = expected_pixels(c, colors, player.update(*angles, t, "smooth" if smooth else "limited"),
                                          camera)
        worst = max(worst, check_picture(img, expect, where, levels=GODOT_PIXEL_LEVELS))
        near = ndimage.binary_dilation(covered, iterations=EDGE_MARGIN)
        assert np.array_equal(img[~near], plain[~near]), f"{where}: pixels away from the ramps changed"
    print(f"Godot {RENDERERS[renderer]}: ramp pixels within {worst:.1f} levels of the expectation")


@pytest.mark.parametrize("renderer", list(RENDERERS), ids=list(RENDERERS.values()))
def test_godot_draws_a_file_without_vertex_colors_as_before(godot_run, renderer):
    """The plain file (no COLOR_0): Godot's pictures against the project's own renderer, with
    tests/test_godot4_engine.py's bar."""
    path = godot_run["paths"]["plain"]
    views = [{"angles": list(a), "time": t, "smooth": s} for a, t, s in VIEWS]
    refs = own_renders([(path, view, godot_run["half"]) for view in views])
    for v, ref in enumerate(refs):
        share = disagreeing(godot_run["shots"][("plain", renderer, v)], ref)
        assert share <= MAX_DISAGREEING, f"{RENDERERS[renderer]} view {v}: {share:.3%} of the pixels disagree"


def test_godot_reader_refuses_broken_vertex_colors(godot_run):
    """Toon25DData (the addon's reader) refuses every broken COLOR_0 that the Python loader refuses
    (tests/test_vertex_colors_clients.py's `broken_color_files`), naming the part and COLOR_0."""
    for name, message in godot_run["refusals"].items():
        assert ": part body: " in message and "COLOR_0" in message, (name, message)
