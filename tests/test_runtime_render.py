"""Headless renders (EGL) against the exact 2D rasterization of the same view, and `toon25d render`.

The reference is `toon25d.reports.rasterize.rasterize_view` (Pillow, no GL) fed with the exact solver's answer
for the view the player shows (in limited mode: the cell it picks). No test here is skipped when
EGL is missing: `headless_context` raises a `RenderError` that says what to install, and the test
fails with it.
"""
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from sample_files import doc_glb, sample_glb, sample_model
from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.runtime import Offscreen, Player, RenderError, headless_context, load_character
from toon25d.runtime import gl_context
from toon25d.reports.rasterize import BACKGROUND, rasterize_view

SIZE = 256
BG = tuple(c / 255 for c in BACKGROUND) + (1.0,)


@pytest.fixture(scope="module")
def ctx():
    return headless_context()


def cell_view(ch, frame):
    y, p, r = ch.grid.cell_angles(frame.cells[0][0])
    return (y, p, frame.root_roll) if ch.grid.roll_mode == "inPlane" else (y, p, r)


def reference(ch, model, frame, camera, time=0.0):
    """The exact solver's drawing of the view the frame shows, through the same camera, as a uint8 array."""
    sol = model_precompute(model).evaluate(euler_to_matrix(*cell_view(ch, frame))[None], time=time)
    colors = sol.colors[0].copy()
    colors[colors[:, 3] <= ch.hidden_alpha, 3] = 0.0
    s = ch.model_scale
    # The file's layering ranks depths that agree to 1e-9 of the model height as ties, drawn in
    # source order (file-format.md 3.1); the reference gets the same ties (the parade's inner ears sit
    # 2e-7 model units behind the ears, a tie: the later inner ear is drawn on top).
    tie = 1e-9 * ch.height / s
    depths = np.round(sol.depths[0] / tie)
    img = rasterize_view([p.triangles for p in model.parts], [sh[0] for sh in sol.shapes], colors, depths,
                         size=SIZE, center=ch.camera.world[:2, 3] / s, scale=camera.pixels_per_unit() * s,
                         background=BACKGROUND, supersample=4)
    return np.asarray(img).astype(int)


def silhouette(img):
    """Pixels the character covers: any visible difference from the background (pale, translucent
    parts such as the ghost's body included)."""
    return np.abs(img[..., :3] - np.array(BACKGROUND)).max(axis=-1) > 4


def compare(ch, model, off, frame, time=0.0):
    """(IoU, parts checked, parts visible, worst anchor color difference) of one view."""
    img = np.asarray(off.image(frame, BG)).astype(int)
    ref = reference(ch, model, frame, off.camera, time)
    a, b = silhouette(img), silhouette(ref)
    iou = (a & b).sum() / max(1, (a | b).sum())
    checked, worst = 0, 0
    visible = np.flatnonzero(frame.visible)
    anchors = off.camera.to_pixels(frame.translation[:, :2], frame.root_roll)
    for i in visible:
        x, y = np.round(anchors[i]).astype(int)
        if not (2 <= x < SIZE - 2 and 2 <= y < SIZE - 2):
            continue
        patch = ref[y - 2:y + 3, x - 2:x + 3, :3]
        if patch.max(axis=(0, 1)).max() - patch.min(axis=(0, 1)).min() > 2 and np.ptp(patch, axis=(0, 1)).max() > 2:
            continue  # an edge runs through the anchor: anti-aliasing differs, not a color question
        checked += 1
        worst = max(worst, int(np.abs(img[y, x, :3] - ref[y, x, :3]).max()))
    return iou, checked, len(visible), worst


@pytest.mark.parametrize("name", ["chick", "mouse", "robot", "ghost", pytest.param("parade", marks=pytest.mark.slow)])
def test_key_views_match_the_2d_rasterization(ctx, name):
    ch = load_character(sample_glb(name))
    model = sample_model(name)
    player = Player(ch)
    off = Offscreen(ch, (SIZE, SIZE), samples=4, ctx=ctx)
    views = [(kv.yaw, kv.pitch, kv.roll, ch.poses[kv.pose].time) for kv in ch.key_views] + [(35, 20, 0, 0.25)]
    for y, p, r, t in views:
        frame = player.update(y, p, r, t, mode="limited")
        iou, checked, visible, worst = compare(ch, model, off, frame, t)
        # Silhouettes: MSAA 4x against a 16x supersampled reference differ along edges only.
        assert iou >= 0.98, (name, (y, p, r), iou)
        # Inside each part: its color, composited as in 2D, to 8-bit rounding (sRGB encode in the shader).
        assert worst <= 2, (name, (y, p, r), worst)
        assert checked >= max(1, visible // 3), (name, (y, p, r), checked, visible)
    off.release()


def test_translucent_part_composites_like_2d(ctx):
    path, src = doc_glb("fading")
    ch = load_character(path)
    model = read_model(src)
    off = Offscreen(ch, (SIZE, SIZE), samples=4, ctx=ctx)
    frame = Player(ch).update(0, 0, 0, mode="limited")
    ear = [p.name for p in ch.parts].index("ear")
    assert 0 < frame.color_srgb[ear, 3] < 1
    img = np.asarray(off.image(frame, BG)).astype(int)
    ref = reference(ch, model, frame, off.camera)
    x, y = np.round(off.camera.to_pixels(frame.translation[ear:ear + 1, :2])[0]).astype(int)
    assert np.abs(img[y, x] - ref[y, x]).max() <= 2
    # Really translucent: neither the ear's own color nor what is under it.
    own = np.round(frame.color_srgb[ear, :3] * 255)
    assert np.abs(img[y, x] - own).max() > 10


def test_transparent_background_and_straight_alpha(ctx):
    ch = load_character(sample_glb("chick"))
    off = Offscreen(ch, (SIZE, SIZE), samples=4, ctx=ctx)
    frame = Player(ch).update(0, 0, 0, mode="limited")
    img = np.asarray(off.image(frame, (0, 0, 0, 0)))
    assert img.shape == (SIZE, SIZE, 4)
    assert img[0, 0, 3] == 0 and img[-1, -1, 3] == 0
    body = int(np.argmax([len(p.triangles) for p in ch.parts]))
    x, y = np.round(off.camera.to_pixels(frame.translation[body:body + 1, :2])[0]).astype(int)
    assert img[y, x, 3] == 255
    # Straight alpha out: an opaque pixel is exactly one part's sRGB color (whichever is on top there).
    colors = np.round(frame.color_srgb[:, :3] * 255)
    assert np.abs(colors - img[y, x, :3]).max(axis=1).min() <= 1
    # And an anti-aliased edge pixel, un-premultiplied, is still a part's color, not darkened.
    edge = (img[..., 3] > 60) & (img[..., 3] < 200)
    assert edge.any()
    ys, xs = np.nonzero(edge)
    near = np.abs(colors[None] - img[ys, xs, None, :3]).max(axis=2).min(axis=1)
    assert np.median(near) <= 12


def test_multisampling_smooths_edges(ctx):
    ch = load_character(sample_glb("chick"))
    frame = Player(ch).update(20, 10, 0).copy()
    counts = []
    for samples in (0, 4):
        off = Offscreen(ch, (128, 128), samples=samples, ctx=ctx)
        counts.append(len(np.unique(np.asarray(off.image(frame, BG)).reshape(-1, 3), axis=0)))
        off.release()
    assert ctx.max_samples >= 4
    assert counts[1] > 2 * counts[0], counts


def test_missing_egl_is_a_clear_error(monkeypatch):
    import moderngl

    def fail(**kwargs):
        raise Exception("libEGL.so.1: cannot open shared object file")
    monkeypatch.setattr(moderngl, "create_context", fail)
    with pytest.raises(RenderError, match="EGL.*libegl1"):
        gl_context.headless_context()


# ---- the command ------------------------------------------------------------------------------

def toon25d(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "toon25d", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def test_render_command_png_gif_and_png_sequence(tmp_path):
    glb = sample_glb("robot")
    out = tmp_path / "one.png"
    done = toon25d("render", glb, "--view=-30,15,0", "--time", "0.3", "--size", "160x120", "--limited", "-o", out)
    assert done.returncode == 0, done.stderr
    im = Image.open(out)
    assert im.size == (160, 120) and im.mode == "RGBA"
    gif = tmp_path / "turn.gif"
    done = toon25d("render", glb, "--turntable", gif, "--frames", "6", "--size", "64x64", "--play")
    assert done.returncode == 0, done.stderr
    im = Image.open(gif)
    assert im.n_frames == 6 and im.size == (64, 64)
    frames = []
    for k in range(6):
        im.seek(k)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    assert all(np.abs(frames[0] - f).max() > 0 for f in frames[1:])  # it turns
    done = toon25d("render", glb, "--turntable", tmp_path / "seq_%02d.png", "--frames", "4", "--size", "48x48",
                   "--background", "#ffffff")
    assert done.returncode == 0, done.stderr
    assert sorted(os.listdir(tmp_path)) == ["one.png", "seq_00.png", "seq_01.png", "seq_02.png", "seq_03.png", "turn.gif"]
    assert Image.open(tmp_path / "seq_00.png").mode == "RGB"


def test_render_command_from_a_source_model_and_its_errors(tmp_path):
    done = toon25d("render", os.path.join(os.path.dirname(sample_glb("chick")), "..", "nope.glb"), "-o", tmp_path / "x.png")
    assert done.returncode == 1 and "no such file" in done.stderr and "Traceback" not in done.stderr
    done = toon25d("render", sample_glb("chick"), "-o", tmp_path / "missing" / "x.png")
    assert done.returncode == 1 and "does not exist" in done.stderr
    done = toon25d("render", sample_glb("chick"), "--view", "a,b", "-o", tmp_path / "x.png")
    assert done.returncode == 2
    done = toon25d("render", sample_glb("chick"), "--turntable", tmp_path / "t.png")
    assert done.returncode == 1 and "%d" in done.stderr
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples", "chick.toon.json")
    done = toon25d("render", src, "--size", "64x64", "-o", tmp_path / "src.png")
    assert done.returncode == 0, done.stderr
    assert Image.open(tmp_path / "src.png").size == (64, 64)
    assert sorted(os.listdir(tmp_path)) == ["src.png"]


def test_writes_are_atomic(tmp_path):
    from toon25d.runtime.atomic_files import WriteError, write_atomic

    target = tmp_path / "out.png"
    target.write_bytes(b"old")

    def half(f):
        f.write(b"partial")
        raise RuntimeError("interrupted")
    with pytest.raises(RuntimeError):
        write_atomic(target, half)
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["out.png"]
    with pytest.raises(WriteError):
        write_atomic(tmp_path / "no" / "x.png", lambda f: f.write(b"x"))
