"""The reference 2D rasterizer: one view of a model from plain arrays (Pillow, no GL).

Each part's triangles are filled in depth order, ascending (larger depth is nearer the viewer and drawn
later), and the part's straight-alpha sRGB color is composited over what is below it ("over" in sRGB, as
a 2D drawing program does). Contact sheets and the paper's figures draw characters with it, and the render
tests compare the player's GL output against it.
"""
import numpy as np
from PIL import Image, ImageDraw

# The background of a drawn view (RGB); tests look for part colors against it.
BACKGROUND = (246, 244, 239)


def rasterize_view(triangles, shapes, colors, depths, *, size, center, scale,
                   background=BACKGROUND, supersample=1):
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
