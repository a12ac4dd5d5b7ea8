"""The reference 2D rasterizer: one view of a model from plain arrays (Pillow, no GL).

Each part's triangles are filled in depth order, ascending (larger depth is nearer the viewer and drawn
later), and the part's straight-alpha sRGB color is composited over what is below it ("over" in sRGB, as
a 2D drawing program does). A part with vertex colors (a gradient fill) has, at each pixel's center, its
vertices' colors interpolated across the triangle there (barycentric, in sRGB) times the part's color, as
the players' shaders do. Contact sheets and the paper's figures draw characters with it, and the render
tests compare the player's GL output against it.
"""
from typing import Optional, Sequence

import numpy as np
from PIL import Image, ImageDraw

# The background of a drawn view (RGB); tests look for part colors against it.
BACKGROUND = (246, 244, 239)


def rasterize_view(triangles: Sequence[np.ndarray], shapes: Sequence[np.ndarray], colors: np.ndarray,
                   depths: np.ndarray, *, size: int | Sequence[int], center: Sequence[float], scale: float,
                   background: Sequence[int] = BACKGROUND, supersample: int = 1,
                   vertex_colors: Optional[Sequence[Optional[np.ndarray]]] = None) -> Image.Image:
    """Draw one view of a model: parts in depth order, straight alpha composited.

    Parameters
    ----------
    triangles : list of P (F_i, 3) int arrays
    shapes : list of P (n_i, 2) arrays
        Vertices in model units (y up), placed.
    colors : (P, 4) array
        sRGB straight alpha, 0..1; alpha 0 parts are not drawn.
    depths : (P,) array
        Larger is nearer, drawn later; ties keep part order.
    size : int or (2,) ints
        Image width and height in pixels.
    center : (2,) floats
        Model point drawn at the image center.
    scale : float
        Pixels per model unit.
    background : (3,) ints
    supersample : int
        Draw this many times larger and box-filter down (anti-aliasing; the
        inside of a part keeps its exact color).
    vertex_colors : list of P ((n_i, 4) array or None), optional
        sRGB straight alpha, 0..1, per vertex (`toon25d.core.Part.vertex_colors`);
        `colors` multiplies them. None (or a None entry) draws the part flat.

    Returns
    -------
    image : PIL.Image.Image
        RGB, ``size`` pixels.
    """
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
        local = px - lo
        box = (int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
        per_vertex = None if vertex_colors is None else vertex_colors[i]
        if per_vertex is not None:
            rgb, mask = _shaded(triangles[i], local, np.asarray(per_vertex, dtype=float), colors[i], hi - lo)
            canvas.paste(rgb, box, mask)
            continue
        mask = Image.new("L", tuple(hi - lo), 0)
        draw = ImageDraw.Draw(mask)
        for tri in triangles[i]:
            draw.polygon([tuple(local[t]) for t in tri], fill=255)
        if alpha < 1.0:
            mask = mask.point([int(round(v * alpha)) for v in range(256)])
        rgb = tuple(int(round(c * 255)) for c in np.clip(colors[i, :3], 0.0, 1.0))
        canvas.paste(rgb, box, mask)
    return canvas.reduce(k) if k > 1 else canvas


def _shaded(triangles, points, vertex_rgba, rgba, box_size):
    """One part's pixels with its vertex colors interpolated across each triangle.

    The pixels covered are those the flat fill covers (the same polygons, drawn
    as triangle numbers); each takes the colors of the vertices of the
    triangle that holds its center (of its own and its neighbours'
    triangles), weighted by the center's barycentric coordinates (clamped to
    the triangle on the part's edge, where the center may lie outside it),
    times the part's color. A triangle whose three vertices have one color takes it
    as it is (no rounding of the weights' sum), so a part whose vertex colors
    are all white is drawn exactly as the flat fill draws it.

    Parameters
    ----------
    triangles : (F, 3) int array
    points : (n, 2) array
        Vertices in the box's pixels.
    vertex_rgba : (n, 4) array
        sRGB straight alpha per vertex.
    rgba : (4,) array
        The part's sRGB straight-alpha color, which multiplies them.
    box_size : (2,) ints
        Width and height of the box, pixels.

    Returns
    -------
    rgb : PIL.Image.Image
        RGB, the box's size.
    mask : PIL.Image.Image
        L: 255 times the alpha where covered, 0 elsewhere.
    """
    width, height = int(box_size[0]), int(box_size[1])
    # Triangle number + 1 at every covered pixel (0: none), drawn in the flat fill's order.
    index = Image.new("I", (width, height), 0)
    draw = ImageDraw.Draw(index)
    for f, tri in enumerate(triangles):
        draw.polygon([tuple(points[t]) for t in tri], fill=f + 1)
    number = np.asarray(index, dtype=np.int64)
    ys, xs = np.nonzero(number)
    out = np.zeros((height, width, 4))
    if len(ys):
        triangles = np.asarray(triangles)
        center = np.stack([xs + 0.5, ys + 0.5], axis=1)
        face = number[ys, xs] - 1
        weights = _barycentric(points[triangles[face]], center)
        # The fill marks a pixel for the last triangle that touches it, which need not hold its center:
        # there the neighbouring pixels' triangles are tried, and the one the center is most inside wins.
        off = np.flatnonzero(weights.min(axis=1) < 0)
        if len(off):
            padded = np.pad(number, 1)
            near = np.stack([padded[ys[off] + 1 + dy, xs[off] + 1 + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)],
                            axis=1) - 1  # (k, 9), -1 where no triangle
            tried = _barycentric(points[triangles[np.maximum(near, 0)]], center[off, None])  # (k, 9, 3)
            score = np.where(near >= 0, tried.min(axis=-1), -np.inf)
            best = np.argmax(score, axis=1)
            face[off] = near[np.arange(len(off)), best]
            weights[off] = tried[np.arange(len(off)), best]
        # A center outside every triangle (the part's own edge) takes the nearest point of its triangle.
        weights = np.clip(weights, 0.0, None)
        weights /= weights.sum(axis=-1, keepdims=True)
        tri_colors = vertex_rgba[triangles[face]]  # (m, 3, 4)
        blended = np.einsum("mk,mkc->mc", weights, tri_colors)
        uniform = np.all(tri_colors == tri_colors[:, :1], axis=(1, 2))
        blended[uniform] = tri_colors[uniform, 0]
        out[ys, xs] = blended * np.asarray(rgba, dtype=float)
    out = np.clip(out, 0.0, 1.0)
    rgb = Image.fromarray(np.round(out[..., :3] * 255).astype(np.uint8), "RGB")
    mask = Image.fromarray(np.round(out[..., 3] * 255).astype(np.uint8), "L")
    return rgb, mask


def _barycentric(corners, points):
    """Barycentric coordinates of points in triangles.

    Parameters
    ----------
    corners : (..., 3, 2) array
        Each triangle's corners.
    points : (..., 2) array
        Broadcast against ``corners[..., 0, :]``.

    Returns
    -------
    weights : (..., 3) array
        Summing to 1; negative outside the triangle. A degenerate triangle gives its centroid's (1/3 each).
    """
    a, b, c = corners[..., 0, :], corners[..., 1, :], corners[..., 2, :]
    e1, e2, d = b - a, c - a, points - a
    det = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]
    safe = np.where(det != 0, det, 1.0)
    u = np.where(det != 0, (d[..., 0] * e2[..., 1] - d[..., 1] * e2[..., 0]) / safe, 1.0 / 3.0)
    v = np.where(det != 0, (e1[..., 0] * d[..., 1] - e1[..., 1] * d[..., 0]) / safe, 1.0 / 3.0)
    return np.stack([1.0 - u - v, u, v], axis=-1)
