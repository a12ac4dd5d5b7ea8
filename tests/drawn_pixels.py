"""drawn_pixels: a key view as toon25d plays it, against Inkscape's own rendering of its layer.

For a drawing (``.svg``) and some of its view layers:

1. **Inkscape** renders each layer alone over white (`inkscape_layers`: one Inkscape call for
   all of them, ``--export-id=LAYER --export-id-only --export-area-page``). Inkscape exports a
   layer whose style is ``display:none`` as a blank page, so the drawing is first copied with
   every layer made visible (a hidden view layer is still a view for toon25d); shapes hidden
   inside a layer stay hidden, as toon25d hides them in that view.
2. **toon25d** imports the drawing, bakes it to a `.glb` in memory, loads it with the runtime
   and renders each view (`toon25d_pages`) with the file's orthographic projection, framed so
   that the image is the same page at the same scale: a page point (x, y) is the model point
   (x - ox, oy - y), where (ox, oy) is the turning point (`drawing_origin`: the root's
   ``data-toon25d-origin``, else the centre of the base view's drawing, as the importer takes
   it).
3. Both images are cropped to the character's box: every pixel that is not background in
   either image, padded by `MARGIN` pixels (`compare`).
4. A pixel **disagrees** when one of its channels differs by more than `THRESHOLD` (0..255).
   The share is the disagreeing pixels over the character's pixels (those that are not
   background in either image): a part that is missing counts in full, however thin it is.

**Round trips** (`exported_key_views`): the imported model goes through ``toon25d export-svg``
(line art back as strokes) and Inkscape's rendering of the exported drawing's layers is compared
with toon25d's key views of the model, framed as the exported page.

Why `THRESHOLD` is 64: toon25d's images are multisampled with 4 samples (the most llvmpipe
offers), so an edge pixel's coverage comes in steps of 1/4, where Inkscape (cairo) computes the
exact coverage; at the strongest edge (black on white) one step is 64 levels. A pixel off by
more than that is more than one coverage step wrong: a shape in a different place, a missing
part, another color. The mesh's outline strays from the drawn curve by at most 0.25% of the
height (the importer's tolerance), under a pixel at these sizes, so curved edges add pixels
within one step too. Measured on Pebble's front view at 96 dpi: 0.64% of its pixels disagree
at 64, 2.9% when toon25d's image is moved by 1 pixel, 6.2% by 3 pixels.
"""
import json
import math
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree
from PIL import Image

from toon25d.authoring import DrawingError, import_drawing
from toon25d.authoring.read_svg import read_svg_file
from toon25d.exporter import export_bytes
from toon25d.runtime import Offscreen, Player, ViewCamera, load_bytes

# Per channel, 0..255: one coverage step of 4-sample antialiasing at a black-on-white edge (see above).
THRESHOLD = 64
# A key view "looks as drawn" when at most this share of the character's pixels disagree: a plain
# drawing measures 0.1-0.4% (edges only), a 1-pixel shift of the whole character 2-3%.
MAX_SHARE = 0.01
# A key view fails with more solid disagreeing pixels than this (`Comparison.solid`): where two
# antialiased seams cross a pixel or two can be; the smallest parts of the test drawings (a 4 x 12
# pupil, a 2.5 px brow) leave many more when missing or hidden.
MAX_SOLID = 4
# Pixels of background kept round the character's box, so an edge that one image draws a pixel
# outside the other's box is still counted.
MARGIN = 4
# A pixel is the character's (not background) when a channel is this far below white: the renderers'
# own rounding of a white background stays within 2 levels.
INK_LEVEL = 3
# Multisampling of toon25d's images: 4, the most llvmpipe offers (a GPU may clamp to more; 4 keeps
# the antialiasing the threshold is sized for).
SAMPLES = 4
# CSS pixels per inch: Inkscape's --export-dpi=96 renders one px-document user unit as one pixel.
CSS_DPI = 96.0
# Inkscape's whole batch of layer exports, seconds (a drawing's layers take under 2 s).
INKSCAPE_TIMEOUT = 120
# `toon25d export-svg` of a test drawing's model, seconds (about 2 s, most of it the imports).
EXPORT_SVG_TIMEOUT = 120
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
SVG_NS = "http://www.w3.org/2000/svg"
# Lengths on the root <svg>, in CSS px per unit.
UNIT_PX = {"": 1.0, "px": 1.0, "pt": 96 / 72, "pc": 16.0, "mm": 96 / 25.4, "cm": 96 / 2.54, "in": 96.0}


@dataclass(frozen=True)
class DrawnView:
    """A view layer of a drawing.

    Attributes
    ----------
    layer : str
        The layer's element id.
    name : str
        The view's name (its label's first word).
    angles : (3,) tuple of float
        Yaw, pitch, roll in degrees.
    time : float
        The time of its pose (0 without poses).
    """

    layer: str
    name: str
    angles: tuple
    time: float


@dataclass(frozen=True)
class Page:
    """The drawing's page and turning point.

    Attributes
    ----------
    view_box : (4,) tuple of float
        x, y, width, height of the root's viewBox (user units).
    size_px : (2,) tuple of float
        The page's width and height in CSS px.
    origin : (2,) tuple of float
        The turning point, page x and y (user units, y down).
    views : dict of str to DrawnView
        By layer id, in document order.
    """

    view_box: tuple
    size_px: tuple
    origin: tuple
    views: dict


@dataclass
class KeyViews:
    """A drawing's key views as Inkscape and toon25d draw them (`key_views`).

    Attributes
    ----------
    page : Page
    inkscape : dict of str to (H, W, 3) uint8 array
        By layer id.
    toon25d : dict of str to (H, W, 3) uint8 array
        By layer id, then the keys of `key_views`'s `extra`.
    document : dict
        The imported source document (what ``toon25d import`` writes).
    model : toon25d.core.Model
    character : toon25d.runtime.Character
        The model baked and loaded, as the players load it.
    """

    page: Page
    inkscape: dict
    toon25d: dict
    document: dict
    model: object
    character: object


@dataclass
class Comparison:
    """Two images of one view, cropped to the character, and how far they agree.

    Attributes
    ----------
    expected, actual : (h, w, 3) uint8 arrays
        Cropped to `box`.
    box : (4,) tuple of int
        x0, y0, x1, y1 of the crop in the page image's pixels.
    disagree : (h, w) bool array
        Pixels with a channel off by more than `threshold`.
    counted : int
        The character's pixels: not background in either image.
    threshold : int
    """

    expected: np.ndarray
    actual: np.ndarray
    box: tuple
    disagree: np.ndarray
    counted: int
    threshold: int

    @property
    def solid(self):
        """Disagreeing pixels whose 3x3 neighbourhood all disagrees: a patch of wrong color (a part
        missing, hidden or misplaced), as opposed to the 1-2 pixel seams antialiasing leaves on edges."""
        d = np.pad(self.disagree, 1)
        h, w = self.disagree.shape
        core = np.ones((h, w), bool)
        for dy in range(3):
            for dx in range(3):
                core &= d[dy:dy + h, dx:dx + w]
        return int(core.sum())

    @property
    def share(self):
        """The disagreeing pixels over the character's pixels (0 when both are empty)."""
        return float(self.disagree.sum()) / self.counted if self.counted else 0.0

    def diff_image(self):
        """Expected | actual | the disagreeing pixels in red over a pale copy of the expected one."""
        pale = (255 - (255 - self.expected.astype(np.int32)) // 4).astype(np.uint8)
        pale[self.disagree] = (220, 0, 0)
        gap = np.full((self.expected.shape[0], 4, 3), 128, np.uint8)
        return Image.fromarray(np.concatenate([self.expected, gap, self.actual, gap, pale], axis=1), "RGB")


def _length_px(text, what):
    """A root width/height (``300``, ``300px``, ``80mm``) in CSS px."""
    t = (text or "").strip()
    number = t.rstrip("abcdefghijklmnopqrstuvwxyz%")
    unit = t[len(number):]
    if unit not in UNIT_PX:
        raise ValueError(f"<svg {what}={text!r}>: give it in px, pt, pc, mm, cm or in")
    return float(number) * UNIT_PX[unit]


def read_page(svg_path):
    """The page, the turning point and the view layers of a drawing, as toon25d reads them.

    Parameters
    ----------
    svg_path : str or os.PathLike

    Returns
    -------
    page : Page

    Raises
    ------
    DrawingError
        The drawing does not read (what the import would say).
    ValueError
        It has no viewBox.
    """
    drawing = read_svg_file(svg_path)
    if drawing.problems:
        raise DrawingError(drawing.problems)
    root = etree.parse(str(svg_path)).getroot()
    vb_text = root.get("viewBox")
    if vb_text is None:
        raise ValueError(f"{svg_path}: the root <svg> has no viewBox (the harness maps pages through it)")
    view_box = tuple(float(v) for v in vb_text.replace(",", " ").split())
    size_px = (_length_px(root.get("width", str(view_box[2])), "width"),
               _length_px(root.get("height", str(view_box[3])), "height"))
    views = {}
    for pose in drawing.poses:
        for v in pose.views:
            views[v.element] = DrawnView(v.element, v.name, tuple(float(a) for a in v.angles), float(pose.time))
    return Page(view_box, size_px, drawing_origin(drawing), views)


def drawing_origin(drawing):
    """(x, y) page point (y down) of the model origin, as the importer takes it.

    The root's ``data-toon25d-origin``, else the middle of the box round every part of the base
    view (``data-toon25d-base``, else the first view), hidden parts included (the importer's
    ``drawing_to_document._origin``).
    """
    text = drawing.root.get("origin")
    if text is not None:
        x, y = (float(v) for v in text.replace(",", " ").split())
        return (x, y)
    views = drawing.poses[0].views
    base = next((v for v in views if v.name == drawing.root.get("base")), views[0])
    pts = np.vstack([pts for part in base.parts for pts, _ in part.loops])
    cx, cy_up = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return (float(cx), float(-cy_up))


def visible_copy(svg_path, out_path):
    """Write the drawing with every layer's own ``display:none`` removed (Inkscape exports a
    hidden layer as a blank page); shapes hidden inside layers stay hidden."""
    tree = etree.parse(str(svg_path))
    for g in tree.getroot().iter(f"{{{SVG_NS}}}g"):
        if g.get(f"{{{INKSCAPE_NS}}}groupmode") != "layer":
            continue
        g.attrib.pop("display", None)
        style = g.get("style")
        if style is not None:
            kept = [s for s in style.split(";") if s.split(":")[0].strip() != "display"]
            g.set("style", ";".join(kept))
    tree.write(str(out_path), xml_declaration=True, encoding="UTF-8")
    return out_path


def inkscape_layers(svg_path, layers, scale=1.0):
    """Inkscape's rendering of each layer alone, over white, the whole page at `scale` pixels per CSS px.

    Parameters
    ----------
    svg_path : str or os.PathLike
    layers : list of str
        Layer element ids.
    scale : float
        Pixels per CSS px (96 dpi times `scale`).

    Returns
    -------
    images : dict of str to (H, W, 3) uint8 array
        By layer id.

    Raises
    ------
    RuntimeError
        Inkscape is missing, or failed (its error output in the message).
    """
    exe = shutil.which("inkscape")
    if exe is None:
        raise RuntimeError("Inkscape is not installed: run bash tools/setup.sh --test (it installs Debian's inkscape)")
    with tempfile.TemporaryDirectory(prefix="drawn-pixels-") as work:
        work = Path(work)
        visible = visible_copy(svg_path, work / "visible.svg")
        actions = ["export-type:png", "export-background:white", "export-background-opacity:1",
                   f"export-dpi:{CSS_DPI * scale:g}", "export-area-page"]
        for k, layer in enumerate(layers):
            actions += [f"export-id:{layer}", "export-id-only", f"export-filename:{work / f'{k}.png'}", "export-do"]
        r = subprocess.run([exe, f"--actions={';'.join(actions)}", str(visible)], capture_output=True, text=True,
                           timeout=INKSCAPE_TIMEOUT)
        images = {}
        for k, layer in enumerate(layers):
            png = work / f"{k}.png"
            if r.returncode != 0 or not png.exists():
                raise RuntimeError(f"inkscape failed on {svg_path} layer {layer!r} (exit {r.returncode}): {r.stderr}")
            with Image.open(png) as im:
                images[layer] = np.asarray(im.convert("RGB")).copy()
    return images


def build_character(model):
    """A model baked and loaded as the players load it (a runtime `Character`)."""
    data, _ = export_bytes(model)
    return load_bytes(data)


def toon25d_pages(character, page, views, image_size, samples=SAMPLES):
    """toon25d's rendering of each view over white, as the page of the drawing (`draw_pages`).

    Drawn in a spawned process: a GL context (Mesa's llvmpipe) maps gigabytes of address space
    that would stay in this one, and later tests fork children under an address-space limit
    (tests/test_hardening_svg.py).
    """
    import concurrent.futures
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        return pool.submit(draw_pages, character, page, views, image_size, samples).result(timeout=600)


def draw_pages(character, page, views, image_size, samples=SAMPLES):
    """toon25d's rendering of each view over white, as the page of the drawing, in this process.

    Parameters
    ----------
    character : toon25d.runtime.Character
    page : Page
    views : dict of str to (yaw, pitch, roll, time)
        Degrees and seconds, by any key.
    image_size : (W, H)
        Pixels: Inkscape's page image's size.
    samples : int

    Returns
    -------
    images : dict of str to (H, W, 3) uint8 array
    """
    w, h = image_size
    vx, vy, vw, vh = page.view_box
    ox, oy = page.origin
    # The page centre in model units (y up about the turning point), then in the root node's frame.
    centre = np.array([vx + vw / 2 - ox, oy - (vy + vh / 2)]) * character.model_scale
    centre = centre * character.root_scale[:2] + character.root_translation[:2]
    unit = character.model_scale * float(character.root_scale[1])
    # ViewCamera fits a square of half size `half` into the image: the shorter side spans 2 half.
    half = (vh / 2 if w >= h else vw / 2) * unit
    camera = ViewCamera(character, (w, h), frame=(centre, half))
    player = Player(character)
    offscreen = Offscreen(character, (w, h), samples)
    try:
        offscreen.set_camera(camera)
        out = {}
        for key, (yaw, pitch, roll, time) in views.items():
            frame = player.update(yaw, pitch, roll, time, "smooth")
            out[key] = np.asarray(offscreen.image(frame, (1.0, 1.0, 1.0, 1.0))).copy()
    finally:
        offscreen.release()
    return out


def mirror_about(image, page, image_size):
    """The page image mirrored left to right about the turning point's vertical line.

    Raises
    ------
    ValueError
        The line is not on a pixel edge or centre (a mirror would need resampling).
    """
    w, _ = image_size
    vx, _, vw, _ = page.view_box
    line = (page.origin[0] - vx) * w / vw          # pixels from the left edge
    twice = 2.0 * line
    if abs(twice - round(twice)) > 1e-6:
        raise ValueError(f"the turning point x={page.origin[0]} is at pixel {line:g}: put it on a pixel edge or centre")
    # Pixel x (centre x + 0.5) mirrors to centre 2 line - x - 0.5, the pixel 2 line - x - 1.
    src = int(round(twice)) - 1 - np.arange(w)
    out = np.full_like(image, 255)
    inside = (src >= 0) & (src < w)
    out[:, inside] = image[:, src[inside]]
    return out


def compare(expected, actual, threshold=THRESHOLD, margin=MARGIN):
    """Crop two page images to the character's box and count the disagreeing pixels.

    Parameters
    ----------
    expected, actual : (H, W, 3) uint8 arrays
        Over white, the same page at the same scale.
    threshold : int
        A pixel disagrees when a channel differs by more than this.
    margin : int
        Pixels of background kept round the box.

    Returns
    -------
    comparison : Comparison
    """
    if expected.shape != actual.shape:
        raise ValueError(f"the images differ in size: {expected.shape} and {actual.shape}")
    e = expected.astype(np.int16)
    a = actual.astype(np.int16)
    ink = ((255 - e) >= INK_LEVEL).any(axis=-1) | ((255 - a) >= INK_LEVEL).any(axis=-1)
    h, w = ink.shape
    if not ink.any():
        box = (0, 0, 0, 0)
    else:
        rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
        box = (max(int(cols[0]) - margin, 0), max(int(rows[0]) - margin, 0),
               min(int(cols[-1]) + 1 + margin, w), min(int(rows[-1]) + 1 + margin, h))
    x0, y0, x1, y1 = box
    disagree = (np.abs(e - a) > threshold).any(axis=-1)[y0:y1, x0:x1]
    return Comparison(expected[y0:y1, x0:x1].copy(), actual[y0:y1, x0:x1].copy(), box, disagree,
                      int(ink.sum()), threshold)


def check(comparison, what, diff_path, max_share=MAX_SHARE, max_solid=MAX_SOLID):
    """Raise AssertionError (with the figures and a diff image written to `diff_path`) when more than
    `max_share` of the character's pixels disagree, or more than `max_solid` of them are solid.

    Returns
    -------
    share : float
    """
    share, solid = comparison.share, comparison.solid
    if share <= max_share and solid <= max_solid:
        return share
    Path(diff_path).parent.mkdir(parents=True, exist_ok=True)
    comparison.diff_image().save(diff_path)
    raise AssertionError(f"{what}: {100 * share:.2f}% of the character's {comparison.counted} pixels disagree "
                         f"(a channel off by more than {comparison.threshold}; at most {100 * max_share:.2f}%), "
                         f"{solid} of them in solid patches (at most {max_solid}); "
                         f"Inkscape | toon25d | disagreeing in red: {diff_path}")


def key_views(svg_path, layers=None, import_options=None, scale=1.0, extra=None):
    """Inkscape's and toon25d's images of a drawing's key views, one Inkscape call and one bake.

    Parameters
    ----------
    svg_path : str or os.PathLike
    layers : list of str, optional
        Layer ids (default: every view layer).
    import_options : toon25d.authoring.ImportOptions, optional
    scale : float
        Pixels per CSS px.
    extra : dict of str to (yaw, pitch, roll, time), optional
        More views for toon25d to render (undrawn ones), by key.

    Returns
    -------
    views : KeyViews
    """
    page = read_page(svg_path)
    layers = list(page.views) if layers is None else list(layers)
    unknown = [layer for layer in layers if layer not in page.views]
    if unknown:
        raise ValueError(f"{svg_path}: no view layer with id {unknown} (view layers: {list(page.views)})")
    inkscape = inkscape_layers(svg_path, layers, scale)
    h, w = next(iter(inkscape.values())).shape[:2]
    expected = (round(page.size_px[0] * scale), round(page.size_px[1] * scale))
    if abs(w - expected[0]) > 1 or abs(h - expected[1]) > 1:
        raise ValueError(f"Inkscape's page image is {w}x{h} pixels, expected {expected[0]}x{expected[1]}")
    wanted = {layer: (*page.views[layer].angles, page.views[layer].time) for layer in layers}
    wanted.update(extra or {})
    result = import_drawing(svg_path, import_options)
    character = build_character(result.model)
    return KeyViews(page, inkscape, toon25d_pages(character, page, wanted, (w, h)), result.document, result.model,
                    character)


def whole_page(svg_path):
    """Widen the root's page to whole CSS px (its width, height and viewBox rounded up; user units and
    the drawing unchanged), so that Inkscape's page image is the page at exactly one pixel a unit."""
    tree = etree.parse(str(svg_path))
    root = tree.getroot()
    x, y, vw, vh = (float(v) for v in root.get("viewBox").replace(",", " ").split())
    if (_length_px(root.get("width"), "width"), _length_px(root.get("height"), "height")) != (vw, vh):
        raise ValueError(f"{svg_path}: the page is not one CSS px a user unit (width, height against the viewBox)")
    w, h = math.ceil(vw), math.ceil(vh)
    root.set("width", str(w))
    root.set("height", str(h))
    root.set("viewBox", f"{x!r} {y!r} {w} {h}")
    tree.write(str(svg_path), xml_declaration=True, encoding="UTF-8")
    return svg_path


def exported_key_views(views, work_dir):
    """The model of `views` through ``toon25d export-svg``: Inkscape's rendering of every layer of the
    exported drawing and toon25d's rendering of the same views, framed as its page.

    Parameters
    ----------
    views : KeyViews
        A drawing's `key_views` (its document and character are used).
    work_dir : pathlib.Path
        Where the model and the exported drawing are written.

    Returns
    -------
    svg_path : pathlib.Path
        The exported drawing (its page widened to whole px, `whole_page`).
    page : Page
        The exported drawing's.
    inkscape, toon25d : dict of str to (H, W, 3) uint8 array
        By the exported drawing's layer id.

    Raises
    ------
    RuntimeError
        ``toon25d export-svg`` failed (its error output in the message).
    """
    model_path = Path(work_dir) / "model.toon.json"
    svg_path = Path(work_dir) / "exported.svg"
    model_path.write_text(json.dumps(views.document))
    r = subprocess.run([sys.executable, "-m", "toon25d", "export-svg", str(model_path), "-o", str(svg_path)],
                       capture_output=True, text=True, timeout=EXPORT_SVG_TIMEOUT)
    if r.returncode != 0:
        raise RuntimeError(f"toon25d export-svg {model_path} failed (exit {r.returncode}): {r.stderr}")
    whole_page(svg_path)
    page = read_page(svg_path)
    inkscape = inkscape_layers(svg_path, list(page.views))
    h, w = next(iter(inkscape.values())).shape[:2]
    wanted = {layer: (*v.angles, v.time) for layer, v in page.views.items()}
    return svg_path, page, inkscape, toon25d_pages(views.character, page, wanted, (w, h))
