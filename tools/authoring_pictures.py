"""Make the pictures of docs/authoring.md (and their two small drawings) in one command.

    .venv/bin/python tools/authoring_pictures.py            # writes docs/authoring/*.png, *.gif, *.svg
    .venv/bin/python tools/authoring_pictures.py --only line-art turn-over

Every picture is made with the commands an artist would type (``toon25d import``, ``export``,
``render``, ``sheet``, and Inkscape's own ``--export-type=png``), run here as subprocesses, then put
side by side with Pillow. docs/authoring.md ("How the pictures on this page were made") gives those commands.

Inkscape's images are rendered over exactly the page area that toon25d's image shows (worked out
from the `.glb`'s camera: `page_window`), at the same size, so that a drawn layer and a toon25d view
line up pixel for pixel.

Same inputs give the same bytes: the drawings are written from the strings below, renders are
offscreen (EGL, the same driver each run) and every PNG and GIF is written by Pillow without dates.
"""
import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from lxml import etree
from PIL import Image, ImageDraw, ImageFont

from toon25d.runtime import load_bytes
from toon25d.runtime.view_camera import ViewCamera

REPO = Path(__file__).resolve().parents[1]
OUT_DIR = REPO / "docs" / "authoring"
PEBBLE = REPO / "samples" / "drawings" / "pebble.svg"
FROG = REPO / "samples" / "drawings" / "frog.svg"
# The CLI next to this Python (the project's venv), so the pictures show this checkout's code.
TOON25D = Path(sys.executable).parent / "toon25d"
FONT_PATH = Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
# What the docs page can carry: a PNG at most ~150 KB, a GIF at most ~600 KB.
MAX_PNG_BYTES = 150_000
MAX_GIF_BYTES = 600_000
# One toon25d or Inkscape command, seconds: the frog's export is the longest (about 20 s of CPU,
# up to a minute on a busy machine).
COMMAND_TIMEOUT = 300
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
SVG_NS = "http://www.w3.org/2000/svg"
WHITE = "#ffffff"
# Caption text colors: the contact sheet's (key views in blue).
INK = (40, 40, 40)
KEY_BLUE = (30, 90, 170)
RULE = (205, 205, 205)
# A pixel counts as drawn (not background) when a channel is this far below white (renderers'
# rounding of a white background stays within 2 levels).
INK_LEVEL = 3
# A pixel disagrees when a channel differs by more than this (tests/drawn_pixels.py's THRESHOLD:
# one coverage step of 4-sample antialiasing at a black-on-white edge).
DISAGREE_LEVEL = 64

PEBBLE_LAYERS = [("layer-front", "front  (base view)"), ("layer-right", "right"), ("layer-back", "back"),
                 ("layer-left", "left")]
PEBBLE_ORIGIN = (300.0, 360.0)
# The views where the three stackings differ most (measured on a 15-degree grid, pitch 0 and +-30,
# plus top and bottom): the drawn left view, a three-quarter view where the ring goes behind the
# belly with --depth drawn, yaw 120 where --depth order shows the face through the body, and top.
DEPTH_VIEWS = [((-90, 0, 0), "left (key)  yaw -90"), ((-30, 0, 0), "yaw -30"), ((120, 0, 0), "yaw 120"),
               ((0, 90, 0), "top  pitch 90")]
DEPTH_MODES = [("drawn", "--depth drawn (default)"), ("anchors", "--depth anchors"), ("order", "--depth order")]

# ------------------------------------------------------------------------------------------ drawings
LINE_ART_SVG = """<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- A head in line art: a toon25d example drawing for docs/authoring.md (made by tools/authoring_pictures.py).
     Two view layers, front and right, stacked on one spot; the left view is made from right, mirrored. -->
<svg width="300" height="300" viewBox="0 0 300 300" version="1.1" id="svg-line-art"
   data-toon25d-name="head" data-toon25d-origin="150 160"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns="http://www.w3.org/2000/svg">
  <g inkscape:groupmode="layer" id="layer-front" inkscape:label="front">
    <ellipse id="f-head" inkscape:label="head" style="fill:#f6d2b0;stroke:#3b2416;stroke-width:4;stroke-linejoin:round" cx="150" cy="160" rx="92" ry="100" />
    <ellipse id="f-eye-r" inkscape:label="eye_r" style="fill:#ffffff;stroke:#3b2416;stroke-width:3" cx="115" cy="140" rx="15" ry="19" />
    <ellipse id="f-pupil-r" inkscape:label="pupil_r" style="fill:#2a1a10" cx="113" cy="144" rx="6" ry="8" />
    <ellipse id="f-eye-l" inkscape:label="eye_l" style="fill:#ffffff;stroke:#3b2416;stroke-width:3" cx="185" cy="140" rx="15" ry="19" />
    <ellipse id="f-pupil-l" inkscape:label="pupil_l" style="fill:#2a1a10" cx="187" cy="144" rx="6" ry="8" />
    <ellipse id="f-nose" inkscape:label="nose" style="fill:#eaa27f;stroke:#3b2416;stroke-width:3" cx="150" cy="172" rx="10" ry="8" />
    <path id="f-brow-r" inkscape:label="brow_r" style="fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 97,108 Q 115,97 132,107" />
    <path id="f-brow-l" inkscape:label="brow_l" style="fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 168,107 Q 185,97 203,108" />
    <path id="f-smile" inkscape:label="smile" style="fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 112,198 Q 150,230 188,198" />
  </g>
  <g inkscape:groupmode="layer" id="layer-right" inkscape:label="right">
    <ellipse id="r-head" inkscape:label="head" style="fill:#f6d2b0;stroke:#3b2416;stroke-width:4;stroke-linejoin:round" cx="150" cy="160" rx="92" ry="100" />
    <ellipse id="r-eye-l" inkscape:label="eye_l" style="display:none;fill:#ffffff;stroke:#3b2416;stroke-width:3" cx="222" cy="140" rx="5" ry="19" />
    <ellipse id="r-pupil-l" inkscape:label="pupil_l" style="display:none;fill:#2a1a10" cx="226" cy="144" rx="2" ry="8" />
    <ellipse id="r-eye-r" inkscape:label="eye_r" style="fill:#ffffff;stroke:#3b2416;stroke-width:3" cx="222" cy="140" rx="7" ry="19" />
    <ellipse id="r-pupil-r" inkscape:label="pupil_r" style="fill:#2a1a10" cx="227" cy="144" rx="3" ry="8" />
    <ellipse id="r-nose" inkscape:label="nose" style="fill:#eaa27f;stroke:#3b2416;stroke-width:3" cx="243" cy="172" rx="8" ry="8" />
    <path id="r-brow-l" inkscape:label="brow_l" style="display:none;fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 212,106 Q 222,99 232,104" />
    <path id="r-brow-r" inkscape:label="brow_r" style="fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 212,106 Q 222,99 232,104" />
    <path id="r-smile" inkscape:label="smile" style="fill:none;stroke:#3b2416;stroke-width:5;stroke-linecap:round" d="M 220,198 Q 231,208 240,196" />
  </g>
</svg>
"""  # noqa: E501  the drawing's markup verbatim, one element a line as Inkscape writes it

# The foot is the same path in both views; in `right` it carries what Inkscape's Object > Flip
# Horizontal writes with "Store transformation: preserved": a mirror about the turning point's x.
FOOT_D = "M 178,196 C 178,214 166,222 146,222 L 104,222 C 90,222 88,208 100,204 L 134,192 C 150,186 178,184 178,196 Z"
TURN_OVER_SVG = f"""<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- A foot drawn flipped in the side view: a toon25d example drawing for docs/authoring.md (made by
     tools/authoring_pictures.py). In `right` the foot is the front's foot after Object > Flip Horizontal. -->
<svg width="300" height="260" viewBox="0 0 300 260" version="1.1" id="svg-turn-over"
   data-toon25d-name="hopper" data-toon25d-origin="150 130"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns="http://www.w3.org/2000/svg">
  <g inkscape:groupmode="layer" id="layer-front" inkscape:label="front">
    <ellipse id="f-body" inkscape:label="body" style="fill:#8cc7e8;stroke:#1e3446;stroke-width:3;stroke-linejoin:round" cx="150" cy="115" rx="62" ry="78" />
    <ellipse id="f-eye-r" inkscape:label="eye_r" style="fill:#1e3446" cx="128" cy="95" rx="8" ry="11" />
    <ellipse id="f-eye-l" inkscape:label="eye_l" style="fill:#1e3446" cx="172" cy="95" rx="8" ry="11" />
    <path id="f-foot" inkscape:label="foot" style="fill:#f0a13a;stroke:#1e3446;stroke-width:3;stroke-linejoin:round" d="{FOOT_D}" />
  </g>
  <g inkscape:groupmode="layer" id="layer-right" inkscape:label="right">
    <ellipse id="r-body" inkscape:label="body" style="fill:#8cc7e8;stroke:#1e3446;stroke-width:3;stroke-linejoin:round" cx="150" cy="115" rx="58" ry="78" />
    <ellipse id="r-eye-l" inkscape:label="eye_l" style="display:none;fill:#1e3446" cx="196" cy="95" rx="3" ry="11" />
    <ellipse id="r-eye-r" inkscape:label="eye_r" style="fill:#1e3446" cx="196" cy="95" rx="4" ry="11" />
    <path id="r-foot" inkscape:label="foot" style="fill:#f0a13a;stroke:#1e3446;stroke-width:3;stroke-linejoin:round" transform="matrix(-1,0,0,1,300,0)" d="{FOOT_D}" />
  </g>
</svg>
"""  # noqa: E501  the drawing's markup verbatim, one element a line as Inkscape writes it


# ------------------------------------------------------------------------------------------ commands
def run_command(args, what):
    """Run a command (list of str); return its stdout and stderr together.

    Raises
    ------
    RuntimeError
        It failed or ran past `COMMAND_TIMEOUT` (its output in the message).
    """
    try:
        r = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=COMMAND_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"{what}: still running after {COMMAND_TIMEOUT} s: {' '.join(map(str, args))}") from None
    if r.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {r.returncode}): {' '.join(map(str, args))}\n{r.stdout}{r.stderr}")
    return r.stdout + r.stderr


def toon25d(*args):
    """`toon25d ARGS...` of this checkout; returns what it printed."""
    return run_command([TOON25D, *args], f"toon25d {args[0]}")


def render(glb, view, out, size):
    """`toon25d render GLB --view=Y,P,R -o OUT --size WxH --background '#ffffff'`, read back as RGB."""
    y, p, r = view
    toon25d("render", glb, f"--view={y:g},{p:g},{r:g}", "-o", out, "--size", f"{size[0]}x{size[1]}",
            "--background", WHITE)
    with Image.open(out) as im:
        return im.convert("RGB")


def import_export(svg, work, stem, *import_options):
    """`toon25d import SVG -o STEM.toon.json [OPTIONS]` then `toon25d export` it to STEM.glb.

    Returns
    -------
    model, glb : Path
    notes : str
        What the import printed.
    """
    model = work / f"{stem}.toon.json"
    glb = work / f"{stem}.glb"
    notes = toon25d("import", svg, "-o", model, *import_options)
    toon25d("export", model, "-o", glb)
    return model, glb, notes


def visible_copy(svg, out, drop_notes=False):
    """Write `svg` with every layer's own ``display:none`` removed (Inkscape exports a hidden layer
    blank; a hidden view layer is still a view), and with ``#`` layers removed when `drop_notes`."""
    tree = etree.parse(str(svg))
    root = tree.getroot()
    for g in list(root.iter(f"{{{SVG_NS}}}g")):
        if g.get(f"{{{INKSCAPE_NS}}}groupmode") != "layer":
            continue
        if drop_notes and (g.get(f"{{{INKSCAPE_NS}}}label") or "").startswith("#"):
            g.getparent().remove(g)
            continue
        g.attrib.pop("display", None)
        style = g.get("style")
        if style is not None:
            g.set("style", ";".join(s for s in style.split(";") if s.split(":")[0].strip() != "display"))
    tree.write(str(out), xml_declaration=True, encoding="UTF-8")
    return out


def inkscape(svg, exports, work):
    """Inkscape's own PNGs of layers of `svg`, over white, in one Inkscape call.

    Parameters
    ----------
    svg : Path
    exports : list of (layer_id or None, area, (w, h))
        A layer alone (``--export-id=LAYER --export-id-only``), or None for every layer but the ``#``
        ones (only as the first export: Inkscape keeps an export id for the exports after it); area is
        (x0, y0, x1, y1) in user units (y down), or None for the page.
    work : Path
        A scratch folder.

    Returns
    -------
    images : list of PIL.Image (RGB)
        In the order of `exports`.
    """
    exe = shutil.which("inkscape")
    if exe is None:
        raise RuntimeError("Inkscape is not installed (Debian: apt-get install inkscape)")
    visible = visible_copy(svg, work / f"{Path(svg).stem}-visible.svg", drop_notes=True)
    actions = ["export-type:png", "export-background:white", "export-background-opacity:1"]
    paths = []
    for k, (layer, area, (w, h)) in enumerate(exports):
        path = work / f"{Path(svg).stem}-inkscape-{k}.png"
        paths.append(path)
        actions.append("export-area-page" if area is None else "export-area:" + ":".join(f"{a:.4f}" for a in area))
        actions += [f"export-width:{w}", f"export-height:{h}"]
        if layer is not None:
            actions += [f"export-id:{layer}", "export-id-only"]
        actions += [f"export-filename:{path}", "export-do"]
    run_command([exe, f"--actions={';'.join(actions)}", visible], "inkscape")
    images = []
    for path in paths:
        with Image.open(path) as im:
            images.append(im.convert("RGB"))
    return images


def page_window(glb, origin, size):
    """The page area (user units, y down) that `toon25d render GLB --size WxH` shows.

    The renderer draws the model point m = (x - ox, oy - y) (page point (x, y), turning point
    (ox, oy)) through the file's camera; this inverts that for the image's corners.

    Parameters
    ----------
    glb : Path
    origin : (2,) floats
        The drawing's turning point (its ``data-toon25d-origin``).
    size : (w, h) ints

    Returns
    -------
    area : (x0, y0, x1, y1) floats
    """
    character = load_bytes(Path(glb).read_bytes())
    camera = ViewCamera(character, size)
    # Screen x, y from scene x, y (z does not move an orthographic image).
    m = camera.mvp()
    ox, oy = origin
    s = character.model_scale
    corners = []
    for ndc_x, ndc_y in ((-1.0, 1.0), (1.0, -1.0)):
        scene = np.linalg.solve(m[:2, :2], np.array([ndc_x, ndc_y]) - m[:2, 3])
        corners.append((ox + scene[0] / s, oy - scene[1] / s))
    (x0, y0), (x1, y1) = corners
    return (x0, y0, x1, y1)


# ------------------------------------------------------------------------------------------ layout
def font(size):
    """DejaVu Sans at `size` pixels (a fixed font, so the labels come out the same on every machine)."""
    if not FONT_PATH.exists():
        raise RuntimeError(f"{FONT_PATH} is missing (Debian: apt-get install fonts-dejavu-core)")
    return ImageFont.truetype(str(FONT_PATH), size)


def titled(image, title, color=INK, size=14, pad=6):
    """The image with a line of text centred above it, on white (widened to the text's width)."""
    f = font(size)
    box = f.getbbox(title)
    strip = size + 2 * pad
    width = max(image.width, box[2] - box[0] + 2 * pad)
    out = Image.new("RGB", (width, image.height + strip), WHITE)
    d = ImageDraw.Draw(out)
    d.text(((width - (box[2] - box[0])) // 2, pad - box[1] + 1), title, fill=color, font=f)
    out.paste(image, ((width - image.width) // 2, strip))
    return out


def side_by_side(images, gap=2):
    """Images in a row, tops aligned, a light rule between them."""
    h = max(im.height for im in images)
    w = sum(im.width for im in images) + gap * (len(images) - 1)
    out = Image.new("RGB", (w, h), WHITE)
    x = 0
    d = ImageDraw.Draw(out)
    for k, im in enumerate(images):
        out.paste(im, (x, 0))
        x += im.width
        if k < len(images) - 1:
            d.rectangle([x, 0, x + gap - 1, h - 1], fill=RULE)
            x += gap
    return out


def stacked(images, gap=2):
    """Images in a column, lefts aligned, a light rule between them."""
    w = max(im.width for im in images)
    h = sum(im.height for im in images) + gap * (len(images) - 1)
    out = Image.new("RGB", (w, h), WHITE)
    y = 0
    d = ImageDraw.Draw(out)
    for k, im in enumerate(images):
        out.paste(im, (0, y))
        y += im.height
        if k < len(images) - 1:
            d.rectangle([0, y, w - 1, y + gap - 1], fill=RULE)
            y += gap
    return out


def ink_box(images, margin=8):
    """(x0, y0, x1, y1): the box round every drawn pixel of same-size images, plus `margin`."""
    drawn = np.zeros(images[0].size[::-1], bool)
    for im in images:
        drawn |= ((255 - np.asarray(im, np.int16)) >= INK_LEVEL).any(axis=-1)
    rows, cols = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    w, h = images[0].size
    return (max(int(cols[0]) - margin, 0), max(int(rows[0]) - margin, 0),
            min(int(cols[-1]) + 1 + margin, w), min(int(rows[-1]) + 1 + margin, h))


def disagreeing_share(a, b):
    """The share of the drawn pixels (not white in either image) where a channel differs by more
    than `DISAGREE_LEVEL`, as tests/drawn_pixels.py counts it."""
    x = np.asarray(a, np.int16)
    y = np.asarray(b, np.int16)
    drawn = ((255 - x) >= INK_LEVEL).any(axis=-1) | ((255 - y) >= INK_LEVEL).any(axis=-1)
    disagree = (np.abs(x - y) > DISAGREE_LEVEL).any(axis=-1)
    return float(disagree.sum()) / max(int(drawn.sum()), 1)


def save_png(image, name):
    """Write `image` to docs/authoring/NAME (fewer colors if it is over `MAX_PNG_BYTES`); return its path."""
    path = OUT_DIR / name
    image.save(path, optimize=True)
    size = path.stat().st_size
    if size > MAX_PNG_BYTES:
        # Fewer colors keep a picture of flat cartoon colors looking the same at a third of the size.
        image.quantize(colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(path, optimize=True)
        size = path.stat().st_size
    print(f"  {path.relative_to(REPO)}: {image.width}x{image.height}, {size / 1000:.0f} KB")
    if size > MAX_PNG_BYTES:
        raise RuntimeError(f"{path}: {size} bytes, over the {MAX_PNG_BYTES} a docs picture may take")
    return path


def check_gif(path):
    """Raise RuntimeError if the GIF at `path` is over `MAX_GIF_BYTES`."""
    size = path.stat().st_size
    print(f"  {path.relative_to(REPO)}: {size / 1000:.0f} KB")
    if size > MAX_GIF_BYTES:
        raise RuntimeError(f"{path}: {size} bytes, over the {MAX_GIF_BYTES} a docs GIF may take")


# ------------------------------------------------------------------------------------------ pictures
def pebble_layers(work):
    """pebble-layers.png: each view layer alone as Inkscape renders it, then all four as stacked."""
    scale = 0.5
    size = (round(600 * scale), round(700 * scale))
    # The stacked picture first: Inkscape keeps an export id for the exports after it.
    exports = [(layer, None, size) for layer, _ in PEBBLE_LAYERS] + [(None, None, size)]
    images = inkscape(PEBBLE, exports[-1:], work) + inkscape(PEBBLE, exports[:-1], work)
    images = images[1:] + images[:1]
    x0, y0, x1, y1 = ink_box(images, margin=10)
    cx, cy = PEBBLE_ORIGIN[0] * scale - x0, PEBBLE_ORIGIN[1] * scale - y0
    panels = []
    for im, (_, title) in zip(images, PEBBLE_LAYERS + [(None, "all four, as stacked")]):
        im = im.crop((x0, y0, x1, y1))
        d = ImageDraw.Draw(im)
        d.line([(cx - 7, cy), (cx + 7, cy)], fill=(220, 30, 30), width=2)
        d.line([(cx, cy - 7), (cx, cy + 7)], fill=(220, 30, 30), width=2)
        panels.append(titled(im, title))
    save_png(side_by_side(panels), "pebble-layers.png")


def pebble_sheet_and_turntable(pebble_model, pebble_glb):
    """pebble-sheet.png and pebble-turntable.gif (24 frames, 200x200), with the CLI alone."""
    toon25d("sheet", pebble_model, "-o", OUT_DIR / "pebble-sheet.png")
    save_png(Image.open(OUT_DIR / "pebble-sheet.png").convert("RGB"), "pebble-sheet.png")
    gif = OUT_DIR / "pebble-turntable.gif"
    toon25d("render", pebble_glb, "--turntable", gif, "--frames", "24", "--size", "200x200")
    check_gif(gif)


def pebble_depth(work, glbs):
    """pebble-depth.png: the three stackings (columns) at the views where they differ (rows)."""
    size = (200, 200)
    columns = []
    for mode, title in DEPTH_MODES:
        cells = []
        for view, _ in DEPTH_VIEWS:
            im = render(glbs[mode], view, work / f"depth-{mode}-{view[0]}-{view[1]}.png", size)
            cells.append(im)
        box = ink_box(cells, margin=6)
        columns.append(titled(stacked([c.crop((0, box[1], size[0], box[3])) for c in cells]), title, size=15))
    # The views' names in a column of their own, level with each row.
    row_h = (columns[0].height - (15 + 12)) // len(DEPTH_VIEWS)
    names = Image.new("RGB", (110, columns[0].height), WHITE)
    d = ImageDraw.Draw(names)
    f = font(13)
    for k, (_, view_title) in enumerate(DEPTH_VIEWS):
        y = 27 + k * (row_h + 0) + row_h // 2
        for j, line in enumerate(view_title.split("  ")):
            d.text((8, y - 10 + 16 * j), line, fill=KEY_BLUE if "key" in line else INK, font=f)
    save_png(side_by_side([names] + columns), "pebble-depth.png")


def line_art(work):
    """line-art.svg and line-art.png: Inkscape's front | toon25d's front, yaw 30, yaw 60, right."""
    svg = OUT_DIR / "line-art.svg"
    svg.write_text(LINE_ART_SVG, encoding="utf-8")
    _, glb, notes = import_export(svg, work, "line-art")
    size = (240, 240)
    area = page_window(glb, (150.0, 160.0), size)
    drawn = inkscape(svg, [("layer-front", area, size)], work)[0]
    views = [((0, 0, 0), "toon25d: front (key)"), ((30, 0, 0), "toon25d: yaw 30"), ((60, 0, 0), "toon25d: yaw 60"),
             ((90, 0, 0), "toon25d: right (key)")]
    renders = [render(glb, v, work / f"line-art-{v[0]}.png", size) for v, _ in views]
    box = ink_box([drawn] + renders, margin=8)
    panels = [titled(drawn.crop(box), "Inkscape: front layer")]
    panels += [titled(im.crop(box), t, KEY_BLUE if "key" in t else INK) for im, (_, t) in zip(renders, views)]
    save_png(side_by_side(panels), "line-art.png")
    return {"notes": notes, "front share": disagreeing_share(drawn, renders[0])}


def mirror_side(work, frog_glb):
    """mirror-side.png: the frog at yaw -90 (not drawn: mirrored from `right`) | Inkscape's `right`
    layer, flipped left to right about the turning point."""
    origin = (200.0, 170.0)
    size = (260, 260)
    x0, y0, x1, y1 = page_window(frog_glb, origin, size)
    # The page area that flips onto toon25d's window: mirrored about the turning point's x.
    mirrored_area = (2 * origin[0] - x1, y0, 2 * origin[0] - x0, y1)
    drawn_right, drawn_flipped = inkscape(FROG, [("layer-right", (x0, y0, x1, y1), size),
                                                 ("layer-right", mirrored_area, size)], work)
    drawn_flipped = drawn_flipped.transpose(Image.Transpose.FLIP_LEFT_RIGHT)
    unseen = render(frog_glb, (-90, 0, 0), work / "frog-left.png", size)
    drawn_side = render(frog_glb, (90, 0, 0), work / "frog-right.png", size)
    box = ink_box([unseen, drawn_flipped, drawn_right, drawn_side], margin=8)
    panels = [titled(unseen.crop(box), "toon25d: yaw -90 (not drawn)"),
              titled(drawn_flipped.crop(box), "Inkscape: right layer, flipped"),
              titled(drawn_right.crop(box), "Inkscape: right layer, as drawn")]
    save_png(side_by_side(panels), "mirror-side.png")
    return {"left vs flipped right share": disagreeing_share(unseen, drawn_flipped),
            "right key vs Inkscape right share": disagreeing_share(drawn_side, drawn_right)}


def turn_over(work):
    """turn-over.svg and turn-over.png: the foot drawn flipped in `right`, at yaw 0, 30, 45, 60, 90."""
    svg = OUT_DIR / "turn-over.svg"
    svg.write_text(TURN_OVER_SVG, encoding="utf-8")
    _, glb, notes = import_export(svg, work, "turn-over")
    size = (200, 200)
    area = page_window(glb, (150.0, 130.0), size)
    front, right = inkscape(svg, [("layer-front", area, size), ("layer-right", area, size)], work)
    yaws = [0, 30, 45, 60, 90]
    renders = [render(glb, (y, 0, 0), work / f"turn-over-{y}.png", size) for y in yaws]
    box = ink_box([front, right] + renders, margin=8)
    titles = ["front (key)", "yaw 30", "yaw 45", "yaw 60", "right (key)"]
    panels = [titled(front.crop(box), "Inkscape: front")]
    panels += [titled(im.crop(box), t, KEY_BLUE if "key" in t else INK) for im, t in zip(renders, titles)]
    panels.append(titled(right.crop(box), "Inkscape: right"))
    save_png(side_by_side(panels), "turn-over.png")
    return {"notes": notes}


def frog_pictures(frog_model, frog_glb):
    """frog-sheet.png and frog-turntable.gif (24 frames, 200x200), with the CLI alone."""
    toon25d("sheet", frog_model, "-o", OUT_DIR / "frog-sheet.png")
    save_png(Image.open(OUT_DIR / "frog-sheet.png").convert("RGB"), "frog-sheet.png")
    gif = OUT_DIR / "frog-turntable.gif"
    toon25d("render", frog_glb, "--turntable", gif, "--frames", "24", "--size", "200x200")
    check_gif(gif)


PICTURES = ["pebble-layers", "pebble", "pebble-depth", "line-art", "mirror-side", "turn-over", "frog"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", choices=PICTURES, default=PICTURES,
                        help="make only these (pebble: the sheet and turntable; frog: the sheet and turntable)")
    args = parser.parse_args(argv)
    wanted = set(args.only)
    start = time.perf_counter()
    figures = {}
    with tempfile.TemporaryDirectory(prefix="authoring-pictures-") as work:
        work = Path(work)
        if "pebble-layers" in wanted:
            pebble_layers(work)
        if wanted & {"pebble", "pebble-depth"}:
            glbs = {}
            model, glbs["drawn"], figures["pebble import"] = import_export(PEBBLE, work, "pebble")
            if "pebble" in wanted:
                pebble_sheet_and_turntable(model, glbs["drawn"])
            if "pebble-depth" in wanted:
                for mode in ("anchors", "order"):
                    _, glbs[mode], _ = import_export(PEBBLE, work, f"pebble-{mode}", "--depth", mode)
                pebble_depth(work, glbs)
        if "line-art" in wanted:
            figures["line-art"] = line_art(work)
        if "turn-over" in wanted:
            figures["turn-over"] = turn_over(work)
        if wanted & {"mirror-side", "frog"}:
            frog_model, frog_glb, figures["frog import"] = import_export(FROG, work, "frog")
            if "frog" in wanted:
                frog_pictures(frog_model, frog_glb)
            if "mirror-side" in wanted:
                figures["mirror-side"] = mirror_side(work, frog_glb)
    for what, value in figures.items():
        print(f"{what}: {value}")
    print(f"done in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
