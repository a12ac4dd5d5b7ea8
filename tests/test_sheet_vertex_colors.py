"""`toon25d sheet` draws gradient fills: `rasterize_view(vertex_colors=...)` interpolates each part's vertex
colors inside its triangles (barycentric, at pixel centers) times the part's color; flat parts are drawn
as they were before vertex colors (the reference below is the rasterizer's flat fill as it stood then).

Tolerances: one 8-bit level where a color is rounded once to 8 bits (an exact value within 0.5 of
it, plus float error); two where a translucent color is rounded and then composited by Pillow (its
color, its mask and the blend each round by up to half a level).
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageDraw

from toon25d.authoring import import_drawing
from toon25d.authoring.polygon_mesh import outline_mesh
from toon25d.core import read_model
from toon25d.reports import contact_sheet as sheet
from toon25d.reports.rasterize import BACKGROUND, rasterize_view

REPO = Path(__file__).resolve().parent.parent
GRADIENT_BELLY = REPO / "tests" / "data" / "gradient_belly.svg"


def flat_reference(triangles, shapes, colors, depths, *, size, center, scale, background=BACKGROUND, supersample=1):
    """The flat rasterizer as it was before vertex colors (commit 507c3a9), for comparison."""
    width, height = (size, size) if np.isscalar(size) else (int(size[0]), int(size[1]))
    k = int(supersample)
    canvas = Image.new("RGB", (width * k, height * k), tuple(background))
    cx, cy = float(center[0]), float(center[1])
    order = np.argsort(np.asarray(depths, dtype=float), kind="stable")
    colors = np.asarray(colors, dtype=float)
    for i in order:
        alpha = float(colors[i, 3])
        if not alpha > 0:
            continue
        px = np.empty_like(np.asarray(shapes[i], dtype=float))
        px[:, 0] = (shapes[i][:, 0] - cx) * scale * k + width * k / 2
        px[:, 1] = height * k / 2 - (shapes[i][:, 1] - cy) * scale * k
        lo = np.floor(px.min(axis=0)).astype(int) - 1
        hi = np.ceil(px.max(axis=0)).astype(int) + 2
        lo = np.maximum(lo, 0)
        hi = np.minimum(hi, [width * k, height * k])
        if np.any(hi <= lo):
            continue
        mask = Image.new("L", tuple(hi - lo), 0)
        draw = ImageDraw.Draw(mask)
        local = px - lo
        for tri in triangles[i]:
            draw.polygon([tuple(local[t]) for t in tri], fill=255)
        if alpha < 1.0:
            mask = mask.point([int(round(v * alpha)) for v in range(256)])
        rgb = tuple(int(round(c * 255)) for c in np.clip(colors[i, :3], 0.0, 1.0))
        canvas.paste(rgb, (int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])), mask)
    return canvas.reduce(k) if k > 1 else canvas


def ellipse_mesh(rx, ry, edge, center=(0.0, 0.0), rotate=0.0):
    """A meshed ellipse: (n, 2) vertices, (F, 3) counter-clockwise triangles."""
    t = np.linspace(0.0, 2 * np.pi, 48, endpoint=False) + rotate
    loop = np.stack([center[0] + rx * np.cos(t), center[1] + ry * np.sin(t)], axis=1)
    mesh = outline_mesh([loop], edge)
    return mesh.vertices, mesh.triangles


def random_scene(rng, parts=4):
    """Seeded random parts: ellipses of random size, place, color (some translucent, one hidden) and depth."""
    triangles, shapes, colors = [], [], []
    for _ in range(parts):
        rx, ry = rng.uniform(4.0, 12.0, size=2)
        v, t = ellipse_mesh(rx, ry, 0.3 * min(rx, ry), center=rng.uniform(-8.0, 8.0, size=2),
                            rotate=rng.uniform(0, np.pi))
        triangles.append(t)
        shapes.append(v)
        colors.append(np.append(rng.uniform(0.0, 1.0, size=3), rng.choice([1.0, 0.5, 0.3, 0.0])))
    return triangles, shapes, np.array(colors), rng.uniform(-1.0, 1.0, size=parts)


# -- flat parts: the same pixels as before -----------------------------------------------------------

@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("supersample", [1, 3])
def test_flat_parts_draw_the_same_pixels_as_before(seed, supersample):
    triangles, shapes, colors, depths = random_scene(np.random.default_rng(seed))
    frame = dict(size=(72, 60), center=(0.5, -0.25), scale=2.3, supersample=supersample)
    want = np.asarray(flat_reference(triangles, shapes, colors, depths, **frame))
    assert np.array_equal(np.asarray(rasterize_view(triangles, shapes, colors, depths, **frame)), want)
    none = [None] * len(shapes)
    assert np.array_equal(np.asarray(rasterize_view(triangles, shapes, colors, depths, vertex_colors=none,
                                                    **frame)), want)


def test_a_sample_sheet_without_vertex_colors_draws_as_before():
    """Every cell of the mouse sample's sheet, exact solver shapes: pixel for pixel the old rasterizer's."""
    model = read_model(REPO / "samples" / "mouse.toon.json")
    assert all(p.vertex_colors is None for p in model.parts)
    cells = sheet.sheet_cells(model)
    views = sheet.solve_cells(model, cells)
    center, scale = sheet.framing(views, 96)
    triangles = [p.triangles for p in model.parts]
    for view in views:
        args = (triangles, view["shapes"], view["colors"], view["depths"])
        frame = dict(size=96, center=center, scale=scale, supersample=2)
        got = rasterize_view(*args, vertex_colors=[p.vertex_colors for p in model.parts], **frame)
        assert np.array_equal(np.asarray(got), np.asarray(flat_reference(*args, **frame)))


@pytest.mark.parametrize("seed", range(3))
def test_white_vertex_colors_draw_as_the_flat_fill(seed):
    """White (1, 1, 1, 1) at every vertex times the part's color is the part's color: the same bytes."""
    triangles, shapes, colors, depths = random_scene(np.random.default_rng(10 + seed))
    white = [np.ones((len(v), 4)) for v in shapes]
    frame = dict(size=64, center=(0.0, 0.0), scale=2.0, supersample=2)
    assert np.array_equal(np.asarray(rasterize_view(triangles, shapes, colors, depths, vertex_colors=white, **frame)),
                          np.asarray(rasterize_view(triangles, shapes, colors, depths, **frame)))


# -- vertex colors: interpolated inside each triangle ---------------------------------------------------

def linear_field(points, gradient, offset):
    """(n, 4) colors linear in position: offset + points @ gradient, which barycentric interpolation
    reproduces exactly inside any triangulation."""
    return offset + points @ gradient


def interior(mask):
    """Pixels whose 3x3 neighbourhood is all covered (no edge pixel: its center may be off the mesh)."""
    m = np.pad(mask, 1)
    out = np.ones_like(mask)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            out &= m[1 + dy:1 + dy + mask.shape[0], 1 + dx:1 + dx + mask.shape[1]]
    return out


@pytest.mark.parametrize("seed", range(3))
def test_a_linear_color_field_is_drawn_exactly(seed):
    rng = np.random.default_rng(seed)
    v, t = ellipse_mesh(*rng.uniform(10.0, 14.0, size=2), edge=2.5, rotate=rng.uniform(0, np.pi))
    # Opaque: every color channel linear, alpha 1; the part's color multiplies it.
    gradient = np.zeros((2, 4))
    gradient[:, :3] = rng.uniform(-0.02, 0.02, size=(2, 3))
    offset = np.array([0.5, 0.5, 0.5, 1.0])
    part = np.array([0.9, 0.8, 1.0, 1.0])
    size, scale = 64, 2.0
    image = np.asarray(rasterize_view([t], [v], part[None], np.zeros(1), size=size, center=(0, 0), scale=scale,
                                      background=(0, 0, 0), vertex_colors=[linear_field(v, gradient, offset)]))
    covered = np.asarray(rasterize_view([t], [v], np.array([[1.0, 1.0, 1.0, 1.0]]), np.zeros(1), size=size,
                                        center=(0, 0), scale=scale, background=(0, 0, 0)))[..., 0] == 255
    ys, xs = np.nonzero(interior(covered))
    assert len(ys) > 1000
    # The model point at each pixel's center (y up).
    at = np.stack([(xs + 0.5 - size / 2) / scale, (size / 2 - (ys + 0.5)) / scale], axis=1)
    want = linear_field(at, gradient, offset)[:, :3] * part[:3] * 255
    assert np.abs(image[ys, xs] - want).max() <= 1.0  # one 8-bit rounding
    assert len(np.unique(image[ys, xs], axis=0)) > 20  # a gradient, not a flat fill


def test_translucent_vertex_colors_are_composited_over_what_is_below():
    v, t = ellipse_mesh(12.0, 12.0, edge=2.5)
    gradient = np.zeros((2, 4))
    gradient[0, 3] = 0.03  # alpha from 0.14 to 0.86 left to right; the color stays
    offset = np.array([0.2, 0.4, 1.0, 0.5])
    background = np.array([250, 240, 10])
    size, scale = 64, 2.0
    image = np.asarray(rasterize_view([t], [v], np.array([[1.0, 1.0, 1.0, 1.0]]), np.zeros(1), size=size,
                                      center=(0, 0), scale=scale, background=tuple(background),
                                      vertex_colors=[linear_field(v, gradient, offset)]))
    covered = np.any(image != background, axis=-1)
    ys, xs = np.nonzero(interior(covered))
    at = np.stack([(xs + 0.5 - size / 2) / scale, (size / 2 - (ys + 0.5)) / scale], axis=1)
    rgba = linear_field(at, gradient, offset)
    want = rgba[:, :3] * 255 * rgba[:, 3:] + background * (1 - rgba[:, 3:])
    assert np.abs(image[ys, xs] - want).max() <= 2.0  # color, mask and blend each rounded


def test_a_part_hidden_in_a_view_draws_nothing_whatever_its_vertex_colors():
    v, t = ellipse_mesh(10.0, 8.0, edge=2.5)
    image = rasterize_view([t], [v], np.array([[1.0, 0.0, 0.0, 0.0]]), np.zeros(1), size=48, center=(0, 0),
                           scale=2.0, vertex_colors=[np.ones((len(v), 4))])
    assert np.all(np.asarray(image) == BACKGROUND)


# -- the sheet shows gradients -------------------------------------------------------------------------

def test_the_sheet_of_a_gradient_drawing_shows_its_gradients():
    model = import_drawing(str(GRADIENT_BELLY)).model
    shaded = [p for p in model.parts if p.vertex_colors is not None]
    assert {p.name for p in shaded} == {"belly", "cheek"}
    flat = dataclasses.replace(model, parts=[dataclasses.replace(p, vertex_colors=None) for p in model.parts])
    solver = sheet.model_precompute(model)
    page = np.asarray(sheet.render_sheet(model, size=128, supersample=1, solver=solver), dtype=int)
    plain = np.asarray(sheet.render_sheet(flat, size=128, supersample=1, solver=solver), dtype=int)
    differ = np.any(page != plain, axis=-1)
    assert differ.sum() > 2000  # the belly in most cells
    colors = page[differ]
    assert len(np.unique(colors, axis=0)) > 40  # gradients, not two flat fills
    # Every drawn color is inside the range of the parts' vertex colors (times the part's color), per
    # channel: interpolation never leaves it (one level: 8-bit rounding). Opaque parts, no anti-aliasing.
    assert all(np.all(p.vertex_colors[:, 3] == 1.0) and p.color[3] == 1.0 for p in shaded)
    rgb = np.concatenate([p.vertex_colors[:, :3] * p.color[:3] for p in shaded]) * 255
    assert np.all(colors >= rgb.min(axis=0) - 1) and np.all(colors <= rgb.max(axis=0) + 1)
    # ...and spans most of it: the light top and the dark bottom of the belly both show.
    belly = next(p for p in shaded if p.name == "belly")
    span = np.ptp(belly.vertex_colors[:, :3] * belly.color[:3] * 255, axis=0)
    assert np.all(np.ptp(colors, axis=0) >= 0.8 * span)
