"""Per-vertex colors (glTF ``COLOR_0``) in the clients: three.js (GLTFLoader and the preview page's own
player) and Blender. glTF says the material's base color factor multiplies COLOR_0; toon25d's
factor is the color table's (linear) color, so a client shows table color x vertex color.

The files are made here (`ramp_file`), not by the exporter: the chick exported with the defaults,
then a COLOR_0 accessor added to two parts' primitives: a left-to-right ramp of two linear colors
over the part's rest vertices (`RAMPS`), its bytes appended to the buffer. ``body`` gets a float VEC4
ramp and a white color (material factor and color table), as the SVG importer gives a gradient
fill; ``beak`` a float VEC3 ramp times its own color. The Khronos validator must accept the file.

`expected_pixels` draws, on the CPU, what a client must show where a ramp part is on top: the
vertex colors interpolated over its placed triangles (barycentric, as a rasterizer does), times
the part's color, in sRGB, at pixels well inside the part (every pixel of a 7 x 7 window around it
covered by that part alone, so edges and antialiasing do not count). tests/test_vertex_colors_godot4.py
uses the same file and expectation for Godot 4.
"""
import functools
import json
import os
import pathlib
import shutil
import struct
import subprocess
import tempfile
import atexit

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

from sample_files import REPO, pack_glb, sample_glb, split_glb
from preview_browser import Missing, launch
from toon25d.preview_server import glb_of, write_page
from toon25d.runtime import Player, load_character
from toon25d.file_format import part_table as pt
from toon25d.runtime.view_camera import ViewCamera

pytestmark = pytest.mark.needs_node

WEB = os.path.join(REPO, "tools", "web")
PLAY_CELLS = os.path.join(WEB, "play_cells.mjs")
BLENDER_PYTHON = os.path.join(REPO, ".venv-blender", "bin", "python")
BLENDER_PLAYER = os.path.join(REPO, "tools", "blender", "play_cells.py")
SETUP = "run bash tools/setup.sh --test"
SAMPLE = "chick"
# part: (linear RGBA or RGB at the part's leftmost rest vertex, at its rightmost, white color?)
RAMPS = {
    "body": ((0.9, 0.1, 0.1, 1.0), (0.1, 0.2, 0.9, 1.0), True),
    "beak": ((1.0, 1.0, 1.0), (0.1, 0.9, 0.1), False),
}
F32 = 2.0 ** -24  # float32 rounding, relative (half an ulp)
USHORT = 65535
# Pixels whose whole 7 x 7 window is the same part: two rasterizers (and their antialiasing)
# disagree only along edges, a pixel or two wide.
INSIDE = 7
# 8-bit levels a client's pixel may differ from the CPU expectation: the expectation is exact
# float math rounded once; a GPU interpolates in float32 (or less), converts linear -> sRGB with
# its own pow, and rounds: 1-2 levels measured; 4 still fails on a swapped or missing ramp
# (the ramp's ends differ by over 100 levels, the middle by over 40 from either end).
PIXEL_LEVELS = 4
# The least share of its ramp a part's inside pixels must span: enough that one flat color cannot
# pass (0.4 of either ramp is over 40 levels in some channel); the beak's inside spans about half.
MIN_SPAN = 0.4
# Pixels around a part's edge that its antialiasing (4x multisampling) may touch.
EDGE_MARGIN = 2

_FOLDER = tempfile.mkdtemp(prefix="toon25d-vertex-colors-")
atexit.register(shutil.rmtree, _FOLDER, True)


def srgb_to_linear(c):
    c = np.asarray(c, dtype=float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    c = np.clip(np.asarray(c, dtype=float), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def ramp(rest, start, end):
    """(n, k) float32 colors: `start` at the leftmost vertex of `rest` (n, 2), `end` at the rightmost,
    linear in x between."""
    x = rest[:, 0]
    t = (x - x.min()) / (x.max() - x.min())
    return ((1.0 - t)[:, None] * np.asarray(start) + t[:, None] * np.asarray(end)).astype(np.float32)


def _accessor_array(doc, bin_chunk, index, dtype="<f4"):
    acc = doc["accessors"][index]
    n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc["type"]]
    view = doc["bufferViews"][acc["bufferView"]]
    size = np.dtype(dtype).itemsize
    if view.get("byteStride", size * n) != size * n:
        raise ValueError(f"accessor {index} is interleaved")
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    return start, np.frombuffer(bin_chunk, dtype, acc["count"] * n, start).reshape(-1, n)


def ramp_file(source, out, ramps=RAMPS):
    """`source` (.glb) with COLOR_0 ramps added to the parts of `ramps`, written to `out`.

    Returns
    -------
    colors : dict
        {part index: (n, 3 or 4) float32 COLOR_0 as written}.
    """
    doc, bin_chunk = split_glb(open(source, "rb").read())
    ext = doc["extensions"]["TOON25D_view_grid"]
    blob = bytearray(bin_chunk)
    names = [p["name"] for p in ext["parts"]]
    colors = {}
    for name, (start, end, white) in ramps.items():
        i = names.index(name)
        part = ext["parts"][i]
        prim = doc["meshes"][part["mesh"]]["primitives"][0]
        _, pos = _accessor_array(doc, bin_chunk, prim["attributes"]["POSITION"])
        rgba = ramp(pos[:, :2].astype(float), start, end)
        blob += b"\0" * (-len(blob) % 4)
        doc["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": rgba.nbytes})
        blob += rgba.astype("<f4").tobytes()
        doc["accessors"].append({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                                 "count": len(rgba), "type": "VEC4" if rgba.shape[1] == 4 else "VEC3"})
        prim["attributes"]["COLOR_0"] = len(doc["accessors"]) - 1
        colors[i] = rgba
        if white:
            if part["colorAnimated"]:
                raise ValueError(f"part {name!r}: a white color needs a part whose color does not vary")
            factor = doc["materials"][part["material"]]["pbrMetallicRoughness"]["baseColorFactor"]
            factor[:3] = [1.0, 1.0, 1.0]
            for pose in ext["poses"]:
                at, _ = _accessor_array(doc, bin_chunk, pose["colors"], "<u2")
                P = len(names)
                for k in range(doc["accessors"][pose["colors"]]["count"] // P):
                    struct.pack_into("<3H", blob, at + 8 * (k * P + i), USHORT, USHORT, USHORT)
    doc["buffers"][0]["byteLength"] = len(blob)
    with open(out, "wb") as f:
        f.write(pack_glb(doc, bytes(blob)))
    return colors


@functools.lru_cache(maxsize=None)
def ramp_sample():
    """(path, {part index: COLOR_0}) of the chick with `RAMPS`, made once."""
    out = os.path.join(_FOLDER, f"{SAMPLE}-ramps.glb")
    return out, ramp_file(sample_glb(SAMPLE), out)


def placed_parts(character, frame):
    """Every part's placed vertices at a frame (root frame, before the in-plane roll): list of (n_i, 2)."""
    v = frame.values
    out = []
    for i, part in enumerate(character.parts):
        T = len(part.targets)
        shape = part.rest + (np.tensordot(v[i, pt.W0:pt.W0 + T], part.targets, axes=1) if T else 0.0)
        c, s = v[i, pt.COS], v[i, pt.SIN]
        n = np.hypot(c, s) or 1.0
        c, s = c / n, s / n
        out.append(np.column_stack([c * shape[:, 0] - s * shape[:, 1] + v[i, pt.X],
                                    s * shape[:, 0] + c * shape[:, 1] + v[i, pt.Y]]))
    return out


def expected_pixels(character, colors, frame, camera):
    """What a client must show where a ramp part is on top, well inside it.

    Parameters
    ----------
    character : Character
        The ramp file, loaded.
    colors : dict
        {part index: (n, 3 or 4) COLOR_0}.
    frame : Frame
        `Player.update`'s frame of the view.
    camera : ViewCamera
        The client's camera (its image size).

    Returns
    -------
    expect : dict
        {part index: (pixels (m, 2) int x, y; rgb (m, 3) float, sRGB 0..255; t (m,) the ramp's
        parameter there, 0 left to 1 right)} for the ramp parts on top at m pixels.
    covered : (h, w) bool
        The pixel centers any ramp part covers (on top or under a translucent part).
    """
    w, h = camera.size
    values = frame.values
    shown = values[:, pt.A] > character.hidden_alpha
    placed = placed_parts(character, frame)
    ys, xs = np.mgrid[0:h, 0:w]
    centers = np.column_stack([xs.ravel() + 0.5, ys.ravel() + 0.5])
    top = np.full(h * w, -1)
    covered = np.zeros(h * w, bool)
    top_z = np.full(h * w, -np.inf)
    bary = {}
    # Farthest first, ties by part index (a later part on top): the players' draw order.
    for i in sorted(np.flatnonzero(shown), key=lambda i: (values[i, pt.Z], i)):
        px = camera.to_pixels(placed[i], frame.root_roll)
        tri = character.parts[i].triangles
        a, b, c = px[tri[:, 0]], px[tri[:, 1]], px[tri[:, 2]]
        hit = np.zeros(h * w, bool)
        weights = np.zeros((h * w, 3))
        for t in range(len(tri)):
            lo = np.floor(np.minimum(np.minimum(a[t], b[t]), c[t])).astype(int)
            hi = np.ceil(np.maximum(np.maximum(a[t], b[t]), c[t])).astype(int)
            if hi[0] < 0 or hi[1] < 0 or lo[0] >= w or lo[1] >= h:
                continue
            gx, gy = np.meshgrid(np.arange(max(lo[0], 0), min(hi[0], w)), np.arange(max(lo[1], 0), min(hi[1], h)))
            idx = (gy * w + gx).ravel()
            p = centers[idx]
            m = np.column_stack([b[t] - a[t], c[t] - a[t]])
            if abs(np.linalg.det(m)) < 1e-12:
                continue
            uv = np.linalg.solve(m, (p - a[t]).T).T
            l1, l2 = uv[:, 0], uv[:, 1]
            inside = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1)
            idx = idx[inside]
            hit[idx] = True
            if i in colors:
                tv = tri[t]
                weights[idx] = np.column_stack([1 - l1[inside] - l2[inside], l1[inside], l2[inside]])
                bary.setdefault(i, {}).update({int(k): (tv, wk) for k, wk in zip(idx, weights[idx])})
        z = values[i, pt.Z]
        if i in colors:
            covered |= hit
        on = hit & (z >= top_z)
        top[on], top_z[on] = i, z
    top = top.reshape(h, w)
    expect = {}
    r = INSIDE // 2
    for i, rgba in colors.items():
        same = np.ones((h, w), bool)
        mine = top == i
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                same &= np.roll(np.roll(mine, dy, axis=0), dx, axis=1)
        same[:r], same[-r:], same[:, :r], same[:, -r:] = False, False, False, False
        pix = np.argwhere(same)[:, ::-1]
        base = srgb_to_linear(values[i, pt.R:pt.B + 1])
        x = character.parts[i].rest[:, 0]
        t_vertex = (x - x.min()) / (x.max() - x.min())
        rgb, ts = [], []
        for xpix, ypix in pix:
            tv, wk = bary[i][int(ypix * w + xpix)]
            rgb.append(255.0 * linear_to_srgb(base * (wk @ rgba[tv, :3])))
            ts.append(float(wk @ t_vertex[tv]))
        expect[i] = (pix, np.array(rgb).reshape(-1, 3), np.array(ts))
    return expect, covered.reshape(h, w)


def ramp_samples(expect, count=3):
    """Up to `count` pixels per ramp part: nearest its ramp's left end, middle and right end (by
    the ramp's parameter), {part: (pixels (k, 2), rgb (k, 3), t (k,))}."""
    out = {}
    for i, (pix, rgb, t) in expect.items():
        if not len(t):
            continue
        pick = sorted({int(np.argmin(np.abs(t - goal))) for goal in np.linspace(t.min(), t.max(), count)})
        out[i] = (pix[pick], rgb[pick], t[pick])
    return out


def check_picture(got, expect, where, levels=PIXEL_LEVELS, samples_only=False):
    """Assert a client's (h, w, 3+) picture shows `expect` (`expected_pixels`) within `levels`;
    returns the worst difference in 8-bit levels. Every inside pixel is compared unless
    `samples_only` (then the ramp's ends and middle, `ramp_samples`)."""
    worst = 0.0
    chosen = ramp_samples(expect) if samples_only else expect
    for i, (pix, rgb, t) in chosen.items():
        assert len(pix) >= (3 if samples_only else 20), f"{where}: part {i} is on top at only {len(pix)} pixels"
        shown = got[pix[:, 1], pix[:, 0], :3].astype(float)
        d = np.abs(shown - rgb).max(axis=1)
        k = int(np.argmax(d))
        assert d[k] <= levels, (f"{where}: part {i} at pixel {tuple(pix[k])} (ramp at {t[k]:.2f}) shows "
                                      f"{shown[k]}, expected {np.round(rgb[k], 1)}")
        assert t.max() - t.min() > MIN_SPAN, f"{where}: part {i} shows only {t.min():.2f}..{t.max():.2f} of its ramp"
        worst = max(worst, float(d.max()))
    return worst


# ---- the file ----------------------------------------------------------------------------------

def test_ramp_file_is_valid_gltf():
    """The Khronos validator accepts the ramp file (COLOR_0 as glTF specifies it), and the reference
    loader reads it with the colors set up as intended."""
    from toon25d.exporter.gltf_validator import ValidatorUnavailable, validate_glb
    path, colors = ramp_sample()
    try:
        report = validate_glb(path)
    except ValidatorUnavailable as e:
        pytest.fail(str(e))
    issues = report["issues"]
    assert issues["numErrors"] == 0, json.dumps(issues["messages"][:10], indent=1)
    assert issues["numWarnings"] == 0, json.dumps(issues["messages"][:10], indent=1)
    c = load_character(path)
    names = [p.name for p in c.parts]
    assert sorted(names[i] for i in colors) == sorted(RAMPS)
    body = names.index("body")
    np.testing.assert_array_equal(c.poses[0].colors[:, body, :3], 1.0)  # the table is white there
    # The ramp's ends are the chosen colors (float32).
    for i, rgba in colors.items():
        start, end, _ = RAMPS[names[i]]
        x = c.parts[i].rest[:, 0]
        np.testing.assert_allclose(rgba[np.argmin(x)], start, atol=F32)
        np.testing.assert_allclose(rgba[np.argmax(x)], end, atol=F32)


def test_expected_pixels_follow_the_ramp():
    """The CPU expectation itself: at the front view the body's pixels go from its left color to
    its right color, left to right (a wrong barycentric or projection would scramble them)."""
    path, colors = ramp_sample()
    c = load_character(path)
    frame = Player(c).update(0, 0, 0, 0.0, "smooth")
    expect, covered = expected_pixels(c, colors, frame, ViewCamera(c, (256, 256)))
    body = [p.name for p in c.parts].index("body")
    pix, rgb, t = expect[body]
    assert len(pix) > 500
    assert np.corrcoef(pix[:, 0], t)[0, 1] > 0.95, "the ramp parameter grows to the right"
    left, right = rgb[np.argmin(t)], rgb[np.argmax(t)]
    assert left[0] > right[0] + 60 and right[2] > left[2] + 60, (left, right)


# ---- three.js: GLTFLoader ----------------------------------------------------------------------

def node():
    exe = shutil.which("node")
    if not exe:
        pytest.fail(f"Node is not installed: {SETUP}")
    if not os.path.isfile(os.path.join(WEB, "node_modules", "three", "package.json")):
        pytest.fail(f"tools/web/node_modules has no three: {SETUP}")
    return exe


def play_cells(path, cells):
    run = subprocess.run([node(), PLAY_CELLS, path, "--color-tracks"], input=json.dumps(cells),
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-4000:]
    assert "THREE.GLTFLoader" not in run.stderr, run.stderr
    return json.loads(run.stdout)


def test_gltfloader_materials_use_the_vertex_colors():
    """three.js's GLTFLoader: a part with COLOR_0 has a "color" attribute equal to the file's and a
    material with vertexColors on (so three.js multiplies its color by them), also after
    color_tracks.mjs's tracks played; every other part has neither, as in the file without COLOR_0."""
    path, colors = ramp_sample()
    c = load_character(path)
    cells = [0, c.cell_count // 2, c.cell_count - 1]
    out = play_cells(path, cells)
    plain = play_cells(sample_glb(SAMPLE), cells)
    for i, (mine, before) in enumerate(zip(out["parts"], plain["parts"])):
        assert before["vertexColors"] is False and "colorAttribute" not in before, before["name"]
        if i not in colors:
            assert mine["vertexColors"] is False and "colorAttribute" not in mine, mine["name"]
            continue
        assert mine["vertexColors"] is True, mine["name"]
        attr = mine["colorAttribute"]
        assert attr["itemSize"] == colors[i].shape[1] and not attr["normalized"]
        np.testing.assert_array_equal(np.array(attr["values"], np.float32).reshape(colors[i].shape), colors[i])
        for pose in out["poses"]:
            assert all(pose["recipe"][i]["vertexColors"]), "the color tracks keep the vertex colors"
    # The white part's material color is white (its factor), the others' as without COLOR_0.
    body = [p.name for p in c.parts].index("body")
    np.testing.assert_allclose(out["parts"][body]["color"], [1, 1, 1], atol=F32)
    for i in range(len(c.parts)):
        if i != body:
            assert out["parts"][i]["color"] == plain["parts"][i]["color"]


# ---- three.js: the preview page's player (load.js, scene.js) ------------------------------------

PAGE_SIZE = (256, 256)
PAGE_VIEWS = [(0, 0, 0, "smooth"), (35, 10, 0, "smooth"), (-60, 15, 0, "limited")]


@pytest.fixture(scope="module")
def browser():
    try:
        b = launch()
    except Missing as e:
        pytest.fail(f"the page tests need a real Chromium: {e}")
    yield b
    b.close()


def page_url(path, y, p, r, mode):
    return pathlib.Path(path).as_uri() + f"#view={y},{p},{r}&time=0&mode={mode}&ui=0&bg=transparent"


def page_shots(browser, glb, tmp_path, stem):
    html = tmp_path / f"{stem}.html"
    write_page(glb_of(glb), str(html), embed=True)
    shots = []
    y, p, r, mode = PAGE_VIEWS[0]
    page = browser.open(page_url(html, y, p, r, mode), PAGE_SIZE)
    try:
        for k, (y, p, r, mode) in enumerate(PAGE_VIEWS):
            if k:
                page.eval(f"toon25d.setMode('{mode}'), toon25d.setView({y}, {p}, {r})")
            out = tmp_path / f"{stem}-{k}.png"
            page.screenshot(str(out))
            shots.append(np.asarray(Image.open(out).convert("RGBA")).astype(np.int32))
        log = page.log()
        bad = [m for m in log["console"] if m["type"] in ("error", "warn", "warning")] + log["errors"]
        assert not bad, bad
    finally:
        page.close()
    return shots


@pytest.mark.needs_browser
def test_preview_page_draws_the_ramps(browser, tmp_path):
    """The preview page (load.js reads COLOR_0, scene.js multiplies the table's color by it): at
    every pixel well inside a ramp part, the CPU expectation within PIXEL_LEVELS; everywhere a ramp
    part is not on top, the very pixels of the same file without COLOR_0."""
    path, colors = ramp_sample()
    c = load_character(path)
    player = Player(c)
    got = page_shots(browser, path, tmp_path, "ramps")
    plain = page_shots(browser, sample_glb(SAMPLE), tmp_path, "plain")
    camera = ViewCamera(c, PAGE_SIZE)
    for (y, p, r, mode), img, before in zip(PAGE_VIEWS, got, plain):
        where = f"page at {y},{p},{r} {mode}"
        expect, covered = expected_pixels(c, colors, player.update(y, p, r, 0.0, mode), camera)
        worst = check_picture(img, expect, where)
        # Away from the ramp parts (and a margin for their antialiased edges): unchanged.
        near = ndimage.binary_dilation(covered, iterations=EDGE_MARGIN)
        assert np.array_equal(img[~near], before[~near]), f"{where}: pixels away from the ramps changed"
        print(f"{where}: ramp pixels within {worst:.1f} levels of the expectation")


def broken_color_files(path):
    """(name, bytes): the ramp file with its body's COLOR_0 broken in the ways a loader must refuse."""
    data = open(path, "rb").read()
    doc, bin_chunk = split_glb(data)
    ext = doc["extensions"]["TOON25D_view_grid"]
    body = [p["name"] for p in ext["parts"]].index("body")
    prim = doc["meshes"][ext["parts"][body]["mesh"]]["primitives"][0]
    index = prim["attributes"]["COLOR_0"]
    at, _ = _accessor_array(doc, bin_chunk, index)
    out = []

    def edit(name, change, blob=None):
        d = json.loads(json.dumps(doc))
        change(d, d["accessors"][index], d["meshes"][ext["parts"][body]["mesh"]]["primitives"][0])
        out.append((name, pack_glb(d, bin_chunk if blob is None else blob)))

    for name, value in (("over 1", 1.5), ("under 0", -0.25), ("NaN", float("nan"))):
        blob = bytearray(bin_chunk)
        struct.pack_into("<f", blob, at + 4 * 5, value)
        edit(name, lambda d, a, p: None, bytes(blob))
    edit("unnormalized bytes", lambda d, a, p: a.update(componentType=5121))
    edit("normalized floats", lambda d, a, p: a.update(normalized=True))
    edit("one short", lambda d, a, p: a.update(count=a["count"] - 1))
    edit("VEC2", lambda d, a, p: a.update(type="VEC2"))
    edit("no such accessor", lambda d, a, p: p["attributes"].update(COLOR_0=len(d["accessors"])))
    edit("not an index", lambda d, a, p: p["attributes"].update(COLOR_0="body"))
    return out


@pytest.mark.needs_browser
def test_page_loader_refuses_broken_vertex_colors_like_the_python_loader(browser, tmp_path):
    """Broken COLOR_0 accessors: the page's loader (load.js) and the Python loader give the same
    verdict at the same place, and the well-formed ramp file loads in both."""
    import base64
    from toon25d.preview_server import glb_of, write_page
    from toon25d.runtime import LoadError, load_bytes
    path, _ = ramp_sample()
    cases = [("good", open(path, "rb").read())] + broken_color_files(path)
    html = tmp_path / "plain.html"
    write_page(glb_of(sample_glb(SAMPLE)), str(html), embed=True)
    page = browser.open(page_url(html, 0, 0, 0, "smooth"), PAGE_SIZE)
    try:
        batch = [base64.b64encode(data).decode("ascii") for _, data in cases]
        verdicts = page.eval("(async () => { const m = await import('toon25d-load'); const out = [];"
                             f" for (const b of {json.dumps(batch)}) {{"
                             " const raw = atob(b), bytes = new Uint8Array(raw.length);"
                             " for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);"
                             " try { const c = m.loadGlb(bytes); out.push([true, c.parts.map((p) => !!p.colors)]); }"
                             " catch (e) { out.push([false, e instanceof m.LoadError ? e.where : '(not a LoadError)',"
                             " String(e.message)]); } } return out; })()")
    finally:
        page.close()
    for (name, data), js in zip(cases, verdicts):
        try:
            c = load_bytes(data)
            want = None
        except LoadError as e:
            want = e
        if want is None:
            assert js[0], f"{name}: the Python loader accepts, the page refuses: {js}"
            assert js[1] == [p.vertex_colors is not None for p in c.parts], name
        else:
            assert not js[0], f"{name}: the Python loader refuses at {want.where!r}, the page accepts"
            assert js[1] == want.where, f"{name}: Python refuses at {want.where!r} ({want}), the page at {js[1]!r} ({js[2]})"
            assert js[2] == str(want), f"{name}: the messages differ"
    assert sum(not js[0] for js in verdicts) == len(cases) - 1


# ---- Blender -----------------------------------------------------------------------------------

# Linear: Blender keeps an imported COLOR_0 as a byte color attribute (8-bit sRGB); half an sRGB
# level is at most 0.5 / 255 * 2.275 in linear (the slope of sRGB -> linear at 1).
BLENDER_COLOR_ATOL = 0.5 / 255 * 2.275 + 1e-6


def blender_play(files, tmp_path):
    """play_cells.py's arrays for {key: .glb path} (pose 0's animation at two cells), one Blender run."""
    if not os.access(BLENDER_PYTHON, os.X_OK):
        pytest.fail(f"Blender (the bpy module) is not installed: no {BLENDER_PYTHON}: {SETUP}")
    request = []
    for key, path in files.items():
        c = load_character(path)
        doc, _ = split_glb(open(path, "rb").read())
        animation = doc["animations"][doc["extensions"]["TOON25D_view_grid"]["poses"][0]["animation"]]["name"]
        request.append({"key": key, "glb": path, "parts": [[p.name, list(p.target_names)] for p in c.parts],
                        "plays": [{"animation": animation, "times": [0.5, c.cell_count - 0.5]}]})
    req, out = tmp_path / "request.json", tmp_path / "out.npz"
    req.write_text(json.dumps(request))
    run = subprocess.run([BLENDER_PYTHON, BLENDER_PLAYER, str(req), str(out)], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-4000:]
    return dict(np.load(out))


@pytest.mark.needs_blender
def test_blender_materials_multiply_the_vertex_colors(tmp_path):
    """Blender's importer (default options): a part with COLOR_0 gets it as its rendered color
    attribute, equal to the file's (8-bit sRGB), and its unlit material's emission is the Vertex
    Color node's output times the factor (white for the white part, the part's color for the
    other); parts without COLOR_0, and the plain file, have no color attribute and no such node."""
    path, colors = ramp_sample()
    c = load_character(path)
    got = plain = blender_play({"ramps": path, "plain": sample_glb(SAMPLE)}, tmp_path)
    body = [p.name for p in c.parts].index("body")
    for i, part in enumerate(c.parts):
        assert not plain[f"plain/vertex_colors_used/{i}"] and f"plain/vertex_colors/{i}" not in plain, part.name
        used = bool(got[f"ramps/vertex_colors_used/{i}"])
        assert used == (i in colors), part.name
        if i not in colors:
            assert f"ramps/vertex_colors/{i}" not in got, part.name
            np.testing.assert_array_equal(got["ramps/0/color"][:, i], plain["plain/0/color"][:, i])
            continue
        rgba = np.ones((len(colors[i]), 4))
        rgba[:, :colors[i].shape[1]] = colors[i]
        mine = got[f"ramps/vertex_colors/{i}"]
        assert mine.shape == rgba.shape, part.name
        np.testing.assert_allclose(mine, rgba, rtol=0, atol=BLENDER_COLOR_ATOL, err_msg=part.name)
        factor = [1.0, 1.0, 1.0] if i == body else list(srgb_to_linear(c.poses[0].colors[0, i, :3]))
        np.testing.assert_allclose(got["ramps/0/color"][:, i, :3], np.tile(factor, (2, 1)), rtol=0,
                                   atol=2.275 / 131070 + F32, err_msg=part.name)  # the table's 16 bits
