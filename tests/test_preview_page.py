"""The preview page (`toon25d preview`) in a real Chromium, driven through puppeteer-core.

One headless browser for the module (Debian's chromium; `preview_browser`). The page must draw
what the EGL renderer of `toon25d.runtime` draws (silhouette IoU and colors inside the parts), play
what the Python player computes, keep a clean console, answer drags, buttons and keys, request
nothing from the network, show a hostile file's error in the page, and refuse every file the
Python loader refuses, at the same place. A refined file (test_godot_engine's: axes with "values")
is played against the Python player, and its broken variants are refused with the Python loader's
messages; the web player's axis lookups are checked on hand-built axes. A missing Chromium fails
these tests (never a skip).
"""
import base64
import copy
import json
import math
import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

from preview_browser import REPO, Missing, launch
from sample_files import largest_sample, pack_glb, sample_glb, split_glb
from test_godot_engine import (BROKEN_AXES, HAND_AXES, REFINED, REFINED_ANGLES, axis_probes, check_axis_lookups,
                               export_refined)
from toon25d.preview_server import glb_of, write_page
from toon25d.runtime.preview_page import page_html, side_script
from toon25d.runtime import ImageRenderer, LoadError, Player, RenderOptions, load_bytes, load_character
from toon25d.file_format.grid_axis import coarse_nodes

pytestmark = pytest.mark.needs_browser

SIZE = (256, 256)  # small viewports keep the module fast; the parts still cover thousands of pixels
IOU_MIN = 0.97  # the issue's bar for the silhouette against the EGL render of the same view
COLOR_MAX = 3  # the issue's bar (8-bit levels) for colors inside the parts
# Edges are antialiased by each renderer's own multisampling pattern, so colors are compared where
# the EGL image is flat over a 7x7 window (inside a part, or inside an overlap of translucent parts).
FLAT = 7
# First frame of the largest sample: the issue's goal is 1 s, measured (and reported) by
# benchmarks/bench_preview.py; on this shared 2-core machine with a software GPU a test asserts
# only that it is not several times that.
FIRST_FRAME_BOUND_MS = 4000
DOCS_SHOT = os.path.join(REPO, "docs", "preview-parade.png")


@pytest.fixture(scope="module")
def browser():
    try:
        b = launch()
    except Missing as e:
        pytest.fail(f"the preview tests need a real Chromium: {e}")
    yield b
    b.close()


@pytest.fixture(scope="module")
def refined(tmp_path_factory):
    """The refined file of test_godot_engine (the chick with "values" on its yaw and pitch axes)."""
    return str(export_refined(tmp_path_factory.mktemp("refined") / f"{REFINED}.glb"))


@pytest.fixture(scope="module")
def site(tmp_path_factory, refined):
    """A folder of pages: NAME.html (embedded .glb) for the samples the tests use, and the refined file's."""
    folder = tmp_path_factory.mktemp("preview-pages")
    for name in ("parade", "robot", "ghost", "cat", "chick"):
        write_page(glb_of(sample_glb(name)), str(folder / f"{name}.html"), embed=True)
    write_page(glb_of(refined), str(folder / f"{REFINED}.html"), embed=True)
    return folder


def url(path, **hash_):
    u = pathlib.Path(path).as_uri()
    return u + ("#" + "&".join(f"{k}={v}" for k, v in hash_.items()) if hash_ else "")


def problems(page):
    """Console errors and warnings and uncaught errors the page logged."""
    log = page.log()
    return [f"{m['type']}: {m['text']}" for m in log["console"] if m["type"] in ("error", "warn", "warning", "assert")] \
        + [f"pageerror: {e}" for e in log["errors"]]


def shot(page, path):
    page.screenshot(path)
    return np.asarray(Image.open(path).convert("RGBA")).astype(np.int32)


def premultiplied(img):
    return np.concatenate([img[..., :3] * img[..., 3:4] / 255.0, img[..., 3:4]], axis=-1)


def compare(web, egl):
    """(IoU of the silhouettes, max color difference inside the parts, interior pixels, silhouette pixels)."""
    se, sw = egl[..., 3] > 127, web[..., 3] > 127
    iou = (se & sw).sum() / max(1, (se | sw).sum())
    spread = (ndimage.maximum_filter(egl, size=(FLAT, FLAT, 1)) - ndimage.minimum_filter(egl, size=(FLAT, FLAT, 1)))
    interior = (spread.max(axis=2) <= 1) & (egl[..., 3] > 0)
    diff = np.abs(premultiplied(web) - premultiplied(egl)).max(axis=2)[interior]
    return iou, (float(diff.max()) if diff.size else None), int(interior.sum()), int(se.sum())


# (sample, [(yaw, pitch, roll, time, mode)]): the named and oblique views, both modes, a posed model
# between its poses, a baked roll axis with translucent parts, and a color that changes with the view.
VIEWS = [
    ("parade", [(0, 0, 0, 0, "smooth"), (35, 20, 0, 0, "smooth"), (-120, -30, 15, 0, "smooth"),
                (35, 20, 0, 0, "limited"), (-120, -30, 15, 0, "limited")]),
    ("robot", [(30, 10, 0, 0.37, "smooth"), (150, -20, 0, 0.8, "limited")]),
    ("ghost", [(40, 25, 30, 0, "smooth"), (-70, -10, 100, 0, "limited")]),
    ("cat", [(-60, 15, 0, 0, "smooth")]),
]


@pytest.mark.parametrize("name,views", VIEWS, ids=[v[0] for v in VIEWS])
def test_screenshots_match_the_egl_render(browser, site, tmp_path, name, views):
    character = load_character(sample_glb(name))
    y, p, r, t, mode = views[0]
    page = browser.open(url(site / f"{name}.html", view=f"{y},{p},{r}", time=t, mode=mode, ui=0, bg="transparent"),
                        SIZE)
    renderers = {}
    try:
        for k, (y, p, r, t, mode) in enumerate(views):
            if k:  # the first view comes from the URL, the others through the page's API
                page.eval(f"toon25d.setMode('{mode}'), toon25d.setTime({t}), toon25d.setView({y}, {p}, {r})")
            web = shot(page, tmp_path / f"{name}-{k}.png")
            if mode not in renderers:
                renderers[mode] = ImageRenderer(character, RenderOptions(size=SIZE, mode=mode, samples=4))
            egl = np.asarray(renderers[mode].render(y, p, r, t).convert("RGBA")).astype(np.int32)
            iou, color, interior, area = compare(web, egl)
            where = f"{name} at {y},{p},{r} t={t} {mode}"
            print(f"{where}: IoU {iou:.4f}, colors within {color:.2f} over {interior} of {area} px")
            assert area > 2000, f"{where}: the EGL render shows almost nothing ({area} px)"
            assert iou >= IOU_MIN, f"{where}: silhouette IoU {iou:.4f}"
            assert interior > 0.25 * area, f"{where}: only {interior} of {area} px are part interiors"
            assert color <= COLOR_MAX, f"{where}: colors inside the parts differ by {color:.1f} levels"
        assert problems(page) == []
    finally:
        for rr in renderers.values():
            rr.release()
        page.close()


def test_the_page_plays_what_the_python_player_computes(browser, site, refined):
    """The per-frame values of the JavaScript player against `toon25d.runtime.Player` (a refined file too,
    with views inside its refined intervals)."""
    rng = np.random.default_rng(14)
    for name in ("parade", "robot", "ghost", REFINED):
        character = load_character(refined if name == REFINED else sample_glb(name))
        player = Player(character)
        page = browser.open(url(site / f"{name}.html", ui=0), SIZE)
        views = np.column_stack([rng.uniform(-360, 360, 12), rng.uniform(-100, 100, 12), rng.uniform(-200, 200, 12),
                                 rng.uniform(-1, 3, 12)]).round(3)
        if name == REFINED:
            views = np.concatenate([views, [[y, p, r, 0.0] for y, p, r in REFINED_ANGLES]])
        calls = [[float(a) for a in v] + [mode] for v in views for mode in ("smooth", "limited")]
        got = page.eval("(() => { const a = toon25d.app, out = [];"
                        f" for (const [y, p, r, t, m] of {json.dumps(calls)}) {{"
                        " const f = a.player.update(y, p, r, t, m);"
                        " out.push({angles: [f.yaw, f.pitch, f.roll, f.rootRoll], values: Array.from(f.values),"
                        " nearest: a.player.nearestKeyView(f), weights: a.player.viewWeights(f)}); }"
                        " return out; })()")
        for (y, p, r, t, mode), js in zip(calls, got):
            f = player.update(y, p, r, t, mode)
            np.testing.assert_allclose(js["angles"], [f.yaw, f.pitch, f.roll, f.root_roll], atol=1e-9)
            # Both blend float32 tables; the sums round in a different order (float32: ~1e-7 relative).
            np.testing.assert_allclose(np.array(js["values"]).reshape(f.values.shape), f.values, atol=2e-6)
            weights = player.view_weights(f)
            assert [n for n, _ in js["weights"]] == [n for n, _ in weights]
            np.testing.assert_allclose([w for _, w in js["weights"]], [w for _, w in weights], atol=1e-9)
            assert js["nearest"] == player.nearest_key_view(f)
        assert problems(page) == []
        page.close()


def test_refined_axis_lookups_follow_the_format(browser, site):
    """player.js's axis lookups on test_godot_engine's hand-built axes (coarse nodes from load.js's
    coarseNodes): limited snaps to coarse nodes only; smooth weighs 1 on a node, linearly inside an
    interval, and across the wrap interval (last value to start + 360). load.js's coarseNodes refuses
    the broken axes with view_cells.coarse_nodes' own messages."""
    probes = {name: axis_probes(ax, seed=k) for k, (name, ax) in enumerate(HAND_AXES.items())}
    axes = {**HAND_AXES, **BROKEN_AXES}
    cases = [{"axis": ax, "angles": [a for a, _ in probes.get(name, [])]} for name, ax in axes.items()]
    page = browser.open(url(site / "chick.html", ui=0), SIZE)
    try:
        got = page.eval(
            "(async () => { const P = await import('toon25d-player'), L = await import('toon25d-load');"
            f" return {json.dumps(cases)}.map(({{axis, angles}}) => {{ const a = {{ ...axis }};"
            " if (a.values) {"
            "   try { a.coarse = L.coarseNodes(a.start, a.step, a.count, a.wrap, a.values); }"
            "   catch (e) { return { error: e instanceof RangeError ? e.message : `not a RangeError: ${e}` }; } }"
            " return { values: Array.from({ length: a.count }, (_, i) => P.axisValue(a, i)),"
            "   nearest: angles.map((x) => P.axisNearest(a, x)),"
            "   neighbours: angles.map((x) => P.axisNeighbours(a, x)) }; }); })()")
        report = dict(zip(axes, got))
        for name, axis in HAND_AXES.items():
            r = report[name]
            assert "error" not in r, f"{name}: {r['error']}"
            check_axis_lookups(axis, probes[name], r["nearest"], r["neighbours"], r["values"], f"web, {name}")
        for name, axis in BROKEN_AXES.items():
            with pytest.raises(ValueError) as e:
                coarse_nodes(axis["start"], axis["step"], axis["count"], axis["wrap"],
                             [float(v) for v in axis["values"]])
            assert report[name] == {"error": str(e.value)}, name
        assert problems(page) == []
    finally:
        page.close()


def test_the_largest_sample_shows_its_first_frame_quickly(browser, tmp_path):
    name = largest_sample()
    assert name == "parade"
    path = tmp_path / f"{name}.html"
    write_page(glb_of(sample_glb(name)), str(path), embed=True)
    page = browser.open(url(path), (640, 640), wait="window.toon25d && toon25d.firstShownMs !== null")
    try:
        status, drawn, shown = page.eval("[toon25d.status, toon25d.firstFrameMs, toon25d.firstShownMs]")
        assert status == "ready"
        print(f"\n{name}: first frame drawn {drawn:.0f} ms, shown by {shown:.0f} ms after navigation start")
        assert 0 < drawn <= shown < FIRST_FRAME_BOUND_MS
        assert problems(page) == []
    finally:
        page.close()


def info(page):
    return page.eval("toon25d.info()")


def test_drag_turns_and_shift_drag_rolls(browser, site, tmp_path):
    page = browser.open(url(site / "parade.html"), (400, 400))
    try:
        before = shot(page, tmp_path / "before.png")
        assert info(page)["yaw"] == 0
        page.drag((150, 200), (230, 200))  # 80 px right: yaw up by 0.5 degree a pixel
        i = info(page)
        assert i["yaw"] == pytest.approx(40, abs=1) and i["pitch"] == pytest.approx(0, abs=0.5)
        page.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        after = shot(page, tmp_path / "after.png")
        changed = (np.abs(after - before).max(axis=2) > 8).mean()
        assert changed > 0.02, f"a drag changed only {changed:.1%} of the pixels"
        page.drag((200, 250), (200, 210))  # 40 px up: the front tilts up (pitch down)
        assert info(page)["pitch"] == pytest.approx(-20, abs=1)
        page.drag((200, 200), (260, 200), shift=True)  # shift-drag right: clockwise (roll down)
        i = info(page)
        assert i["roll"] == pytest.approx(-30, abs=1) and i["yaw"] == pytest.approx(40, abs=1)
        assert problems(page) == []
    finally:
        page.close()


def test_buttons_keys_and_the_hud(browser, site):
    page = browser.open(url(site / "parade.html"), (900, 700))
    try:
        character = load_character(sample_glb("parade"))
        page.click("#named-views button[data-action='view:back']")
        assert info(page)["yaw"] == pytest.approx(180)
        page.click("#view")
        page.key("2")
        assert info(page)["yaw"] == pytest.approx(90) and info(page)["nearest"] == "right"
        page.key("5")
        assert info(page)["pitch"] == pytest.approx(90)
        for j, kv in enumerate(character.key_views):
            page.click(f"#key-views button[data-action='key:{j}']")
            i = info(page)
            assert i["key"] == kv.name and i["nearest"] == kv.name
            assert page.eval(f"document.querySelector(\"#key-views button[data-action='key:{j}']\")"
                             ".getAttribute('aria-pressed')") == "true"
        page.click("#mode")
        i = info(page)
        assert i["mode"] == "limited" and len(i["cells"]) == 1
        assert page.eval("document.getElementById('mode').getAttribute('aria-pressed')") == "true"
        page.key("l")
        assert info(page)["mode"] == "smooth" and len(info(page)["cells"]) == 4
        page.eval("toon25d.setView(20, 10, 0)")
        hud = page.eval("document.getElementById('hud').innerText")
        weights = sorted(Player(character).view_weights(Player(character).update(20, 10, 0)), key=lambda nw: -nw[1])
        assert "yaw" in hud and "20.0" in hud and f"nearest key view: {weights[0][0]}" in hud
        assert f"{weights[0][0]} {weights[0][1]:.2f}" in hud and f"{weights[1][0]} {weights[1][1]:.2f}" in hud
        assert page.eval("document.getElementById('play').disabled")  # one pose: nothing to play
        page.key("h")
        assert not info(page)["hud"]
        assert page.eval("getComputedStyle(document.getElementById('hud')).display") == "none"
        assert problems(page) == []
    finally:
        page.close()
    page = browser.open(url(site / "robot.html"), (900, 700))
    try:
        t0 = info(page)["time"]
        page.click("#play")
        deadline = time.monotonic() + 15  # the clock moves with the browser's frames (slow on a loaded machine)
        while info(page)["time"] < t0 + 0.1 and time.monotonic() < deadline:
            time.sleep(0.1)
        i = info(page)
        assert i["playing"] and i["time"] >= t0 + 0.1  # the loop waits for exactly this
        assert len(i["poses"]) in (1, 2)
        page.key(" ")
        t1 = info(page)["time"]
        page.eval("new Promise(r => setTimeout(r, 200))")
        assert info(page)["time"] == t1 and not info(page)["playing"]
        assert problems(page) == []
    finally:
        page.close()


def external_requests(log, allowed):
    """Requests other than the page's own files and data: URLs."""
    return [r["url"] for r in log["requests"] if not r["url"].startswith("data:") and r["url"] not in allowed]


def test_no_network_requests(browser, tmp_path):
    glb = glb_of(sample_glb("chick"))
    embed = tmp_path / "embed.html"
    write_page(glb, str(embed), embed=True)
    side = tmp_path / "side" / "chick.html"
    side.parent.mkdir()
    write_page(glb, str(side))
    for path, allowed in ((embed, [embed.as_uri()]), (side, [side.as_uri(), (side.parent / "chick.glb.js").as_uri()])):
        page = browser.open(url(path), SIZE)
        try:
            assert page.eval("toon25d.status") == "ready"
            page.drag((100, 128), (160, 128))
            log = page.log()
            assert external_requests(log, allowed) == []
            assert [r["url"] for r in log["requests"] if not r["url"].startswith("data:")] == allowed, log
            assert problems(page) == []
        finally:
            page.close()
    # Served by a plain static server: the page and the .glb beside it, from the page's own origin.
    server = subprocess.Popen([sys.executable, "-m", "http.server", "--bind", "127.0.0.1", "0"], cwd=side.parent,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        port = int(re.search(r"port (\d+)", server.stdout.readline()).group(1))
        base = f"http://127.0.0.1:{port}/"
        page = browser.open(base + "chick.html", SIZE)
        try:
            assert page.eval("toon25d.status") == "ready"
            log = page.log()
            assert [r["url"] for r in log["requests"] if not r["url"].startswith("data:")] == \
                [base + "chick.html", base + "chick.glb"]
            assert problems(page) == []
        finally:
            page.close()
    finally:
        server.terminate()
        server.wait(timeout=10)


# ---- hostile files ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def good():
    data = open(sample_glb("chick"), "rb").read()
    doc, bin_chunk = split_glb(data)
    return data, doc, bin_chunk


def python_verdict(data):
    """None if the Python loader (from bytes, as the page reads) accepts, else its error's location."""
    try:
        load_bytes(data)
    except LoadError as e:
        return e.where
    return None


def js_verdicts(page, cases):
    """[(accepted, where, message)] of the page's loader over byte strings."""
    out = []
    for k in range(0, len(cases), 8):
        batch = [base64.b64encode(c).decode("ascii") for c in cases[k:k + 8]]
        out += page.eval("(async () => { const m = await import('toon25d-load'); const out = [];"
                         f" for (const b of {json.dumps(batch)}) {{"
                         " const raw = atob(b), bytes = new Uint8Array(raw.length);"
                         " for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);"
                         " try { const c = m.loadGlb(bytes); out.push([true, c.partCount, c.cellCount]); }"
                         " catch (e) { out.push([false, e instanceof m.LoadError ? e.where : '(not a LoadError)',"
                         " String(e.message)]); } } return out; })()")
    return out


def fuzz_cases(good, n=40, seed=7):
    """Mutations like test_runtime_loader's fuzzers: bytes, JSON values, garbage in the BIN chunk."""
    raw, doc, bin_chunk = good
    rng = np.random.default_rng(seed)
    out = []
    values = [None, True, False, 0, 1, -1, 2**31, 2**32 + 1, 10**9, 0.5, -7.25, "", "VEC3", "STEP", "../x.bin",
              "http://x/y", [], {}, [1, 2], {"a": 1}]
    paths = []

    def walk(node, prefix):
        paths.append(prefix)
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, prefix + (k,))
        elif isinstance(node, list):
            for i, v in enumerate(node[:6]):
                walk(v, prefix + (i,))
    walk(doc, ())
    paths = [p for p in paths if p]
    for _ in range(n):
        b = bytearray(raw)
        for _ in range(rng.integers(1, 9)):
            b[rng.integers(len(b))] = rng.integers(256)
        if rng.random() < 0.3:
            b = b[:rng.integers(len(b))]
        out.append(bytes(b))
    for _ in range(n):
        d = copy.deepcopy(doc)
        for _ in range(rng.integers(1, 4)):
            path = paths[rng.integers(len(paths))]
            parent = d
            try:
                for key in path[:-1]:
                    parent = parent[key]
                if rng.random() < 0.5 or not isinstance(parent, dict):
                    parent[path[-1]] = copy.deepcopy(values[rng.integers(len(values))])
                else:
                    parent.pop(path[-1], None)
            except (KeyError, IndexError, TypeError):
                continue
        out.append(pack_glb(d, bin_chunk))
    words = [0xFFFFFFFF, 0x7FC00000, 0x7F800000, 0, 0xFFFF, 0x4E6E6B28]
    for _ in range(n):
        b = bytearray(bin_chunk)
        for _ in range(rng.integers(1, 21)):
            i = int(rng.integers(len(b) - 4)) & ~3
            w = words[rng.integers(len(words))] if rng.random() < 0.8 else int(rng.integers(2**32))
            struct.pack_into("<I", b, i, w)
        out.append(pack_glb(doc, bytes(b)))
    return out


def test_the_loader_refuses_what_the_python_loader_refuses(browser, site, good):
    """Every file of the Python loader's hostile corpus, and fuzzed ones: the same verdict, at the same place."""
    from test_runtime_loader import corpus

    cases = [data for _, data, _ in corpus(good)]
    assert len(cases) > 50
    cases += fuzz_cases(good)
    page = browser.open(url(site / "chick.html", ui=0), SIZE)
    try:
        verdicts = js_verdicts(page, cases)
        refused = 0
        for k, (data, js) in enumerate(zip(cases, verdicts)):
            want = python_verdict(data)
            if want is None:
                assert js[0], f"case {k}: the Python loader accepts, the page refuses: {js}"
            else:
                refused += 1
                assert not js[0], f"case {k}: the Python loader refuses at {want!r}, the page accepts"
                assert js[1] == want, f"case {k}: Python refuses at {want!r}, the page at {js[1]!r} ({js[2]})"
                assert "unreadable file" not in js[2], js[2]  # every problem found by a located check
        assert refused > 60
        assert problems(page) == []
    finally:
        page.close()


def refined_cases(refined):
    """{name: GLB bytes}: the refined file with its axes' "values" (and what they must agree with) broken,
    or changed in ways a reader must still accept."""
    doc, bin_chunk = split_glb(open(refined, "rb").read())
    out = {}

    def case(name, edit):
        d = copy.deepcopy(doc)
        ext = d["extensions"]["TOON25D_view_grid"]
        edit(ext["axes"])
        # The cell counts the axes make, so that the check reached is the axis's own (the tables then
        # have the wrong length, which both loaders find later).
        counts = [ext["axes"][a]["count"] for a in ("yaw", "pitch", "roll")]
        if all(type(c) is int for c in counts) and math.prod(counts) <= 2**20:
            ext["fidelity"]["cells"] = math.prod(counts) * len(ext["poses"])
            ext["cellCount"] = math.prod(counts)
        out[name] = pack_glb(d, bin_chunk)

    def put(**fields):
        axis = fields.pop("axis", "yaw")
        return lambda axes: axes[axis].update(fields)

    axes = doc["extensions"]["TOON25D_view_grid"]["axes"]
    Y, P, n = axes["yaw"]["values"], axes["pitch"]["values"], axes["yaw"]["count"]
    case("as is", lambda axes: None)
    case("values not a list", put(values=5))
    case("values an object", put(values={"0": -180.0}))
    case("a value not a number", put(values=Y[:3] + ["x"] + Y[4:]))
    case("a value null", put(axis="pitch", values=P[:-1] + [None]))
    case("one value too few", put(values=Y[:-1]))
    case("one value too many", put(values=Y + [175.0]))
    case("count over the uniform cap", put(count=4000))
    case("count over the refined cap", lambda axes: (axes["yaw"].update(count=70000),
                                                     axes.update(pitch={"start": -90.0, "step": 10.0, "count": 1,
                                                                        "wrap": False})))
    case("count 0", put(count=0))
    case("uniform count over its cap", lambda axes: (axes["yaw"].pop("values"), axes["yaw"].update(count=3602)))
    case("uniform again", lambda axes: (axes["yaw"].pop("values"), axes["yaw"].update(count=36)))
    case("values[0] is not start", put(values=[-179.5] + Y[1:]))
    case("start moved", put(start=-170.0))
    case("not increasing", put(values=Y[:5] + [Y[6], Y[5]] + Y[7:]))
    case("a repeated value", put(axis="pitch", values=P[:3] + [P[2]] + P[4:]))
    case("a coarse node moved", put(values=[41.0 if v == 40.0 else v for v in Y]))
    case("a coarse node off by less than the tolerance", put(values=[40.0 + 5e-7 if v == 40.0 else v for v in Y]))
    case("a coarse node off by more than the tolerance", put(values=[40.0 + 5e-6 if v == 40.0 else v for v in Y]))
    case("wrap: a value at start + 360", put(count=n + 1, values=Y + [180.0]))
    case("wrap: a step that does not divide 360", put(step=7.0))
    case("wrap: a coarser step", put(step=20.0))
    case("clamped: the last value off the coarse nodes", put(axis="pitch", count=len(P) + 1, values=P + [93.0]))
    case("clamped: a shorter axis", put(axis="pitch", count=len(P) - 1, values=P[:-1]))
    case("roll: the single value 0 as values", put(axis="roll", values=[0.0]))
    case("roll: values with another value", put(axis="roll", values=[1.0]))
    return out


def test_refined_values_are_refused_like_the_python_loader(browser, site, refined):
    """load.js reads an axis's "values" with the Python loader's rules: the same verdict on every broken
    refined file, at the same place, with the same message."""
    cases = refined_cases(refined)
    page = browser.open(url(site / "chick.html", ui=0), SIZE)
    try:
        verdicts = js_verdicts(page, list(cases.values()))
        refused = 0
        for (name, data), js in zip(cases.items(), verdicts):
            try:
                c = load_bytes(data)
            except LoadError as e:
                refused += 1
                assert not js[0], f"{name}: the Python loader refuses ({e}), the page accepts"
                assert (js[1], js[2]) == (e.where, str(e)), name
            else:
                assert js[0] and js[2] == c.cell_count, f"{name}: the Python loader accepts, the page: {js}"
        assert refused >= 18
        assert problems(page) == []
    finally:
        page.close()


def test_hostile_files_show_their_error_in_the_page(browser, good, tmp_path):
    from test_runtime_loader import corpus

    cases = {name: (data, where) for name, data, where in corpus(good)}
    for name in ("truncated at 60", "accessor byteOffset past its buffer view", "external uri http://example.com/x.bin",
                 "NaN vertex", "perspective camera"):
        data, _ = cases[name]
        want = python_verdict(data)
        path = tmp_path / "hostile.html"
        path.write_text(page_html("chick", "hostile.glb", glb=data))
        page = browser.open(url(path), SIZE)
        try:
            status, message, shown, stage_hidden = page.eval(
                "[toon25d.status, toon25d.error, getComputedStyle(document.getElementById('error')).display,"
                " document.getElementById('stage').hidden]")
            assert status == "error" and shown != "none" and stage_hidden, name
            assert message.startswith(f"hostile.glb: {want}: "), (name, message)
            assert page.eval("document.getElementById('error-text').textContent") == message
            # The page reports it; it throws nothing and logs no error of its own.
            assert problems(page) == [], name
        finally:
            page.close()
    # Beside the page: a .glb.js that is missing, and a .glb.js holding a truncated file.
    side = tmp_path / "side" / "chick.html"
    side.parent.mkdir()
    write_page(glb_of(sample_glb("chick")), str(side))
    os.remove(side.parent / "chick.glb.js")
    page = browser.open(url(side), SIZE)
    try:
        assert page.eval("toon25d.status") == "error"
        assert "cannot read chick.glb.js beside the page" in page.eval("toon25d.error")
    finally:
        page.close()
    (side.parent / "chick.glb.js").write_text(side_script(good[0][:1000], "chick.glb"))
    page = browser.open(url(side), SIZE)
    try:
        assert page.eval("toon25d.error").startswith("chick.glb: header: length field says")
    finally:
        page.close()


# ---- the served page ------------------------------------------------------------------------------

def test_served_page_reloads_on_save_and_shows_a_failed_save(browser, tmp_path):
    from factory import two_view_doc

    doc = two_view_doc()
    src = tmp_path / "twoview.toon.json"
    src.write_text(json.dumps(doc))
    proc = subprocess.Popen([sys.executable, "-m", "toon25d", "preview", str(src), "--serve", "--port", "0", "--for", "90"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        found = re.search(r"at (http://127\.0\.0\.1:\d+/)", line)
        assert found, f"no URL from the server: {line!r} {proc.stderr.read() if proc.poll() is not None else ''}"
        base = found.group(1)
        page = browser.open(base, SIZE)
        assert page.eval("[toon25d.status, toon25d.config.version]") == ["ready", 1]
        page.eval("toon25d.setView(30, 10, 0)")
        page.eval("new Promise(r => setTimeout(r, 400))")  # the view goes into the URL within 0.25 s
        doc["parts"][0]["color"] = "#2266ccff"
        src.write_text(json.dumps(doc))
        page.eval("new Promise(r => setTimeout(r, 50))")
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                if page.eval("window.toon25d && toon25d.status === 'ready' && toon25d.config.version") == 2:
                    break
            except Exception:  # noqa: BLE001  the page is reloading
                pass
            time.sleep(0.2)
        i = info(page)
        assert page.eval("toon25d.config.version") == 2
        assert i["yaw"] == pytest.approx(30, abs=0.01) and i["pitch"] == pytest.approx(10, abs=0.01)
        head = page.eval("Array.from(toon25d.character.poses[0].colors.slice(0, 3), (c) => Math.round(c * 255))")
        assert head == [0x22, 0x66, 0xcc]
        # A broken save: the page keeps the model and shows the located error.
        src.write_text(json.dumps(doc)[:-20])
        deadline = time.monotonic() + 30
        notice = ""
        while time.monotonic() < deadline and not notice:
            notice = page.eval("document.getElementById('notice').hidden ? '' : document.getElementById('notice').textContent")
            time.sleep(0.2)
        assert "twoview.toon.json" in notice and "last good version" in notice
        assert page.eval("[toon25d.status, toon25d.config.version]") == ["ready", 2]
        assert problems(page) == []
        page.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)


# ---- the docs' screenshot -------------------------------------------------------------------------

def test_docs_screenshot(browser, tmp_path):
    """The page as a person sees it (HUD and buttons). TOON25D_WRITE_DOCS=1 writes docs/preview-parade.png."""
    path = tmp_path / "parade.html"
    write_page(glb_of(sample_glb("parade")), str(path), embed=True)
    page = browser.open(url(path, view="35,12,0"), (760, 520))
    try:
        out = tmp_path / "preview-parade.png"
        page.screenshot(out, selector=None, omit_background=False)
        img = np.asarray(Image.open(out).convert("RGB")).astype(int)
        assert img.shape == (520, 760, 3)
        paper = np.array([0xf6, 0xf4, 0xef])
        assert (np.abs(img - paper).max(axis=2) > 40).mean() > 0.1  # the character (and the HUD) are drawn
        hud = page.eval("document.getElementById('hud').innerText")
        assert "parade: 27 parts" in hud and "nearest key view: front_right" in hud
        assert problems(page) == []
        if os.environ.get("TOON25D_WRITE_DOCS"):
            shutil.copyfile(out, DOCS_SHOT)
    finally:
        page.close()
    assert os.path.exists(DOCS_SHOT), "docs/preview-parade.png is missing (TOON25D_WRITE_DOCS=1 writes it)"
