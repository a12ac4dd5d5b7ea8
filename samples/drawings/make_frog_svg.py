"""Write frog.svg: Hop the frog as a cartoonist draws it (four stacked view layers, outlined shapes).

The drawing of issue 20: 17 parts, every shape with a dark 2-3 px outline, a gradient belly,
ellipse eyes in labelled groups, feet that point outward in front (so the near foot is drawn
mirrored, as Inkscape's Flip Horizontal makes it, in the side view), a smile drawn as an open
stroked line, and four layers: front, right, back, top.

The drawing is the deliverable; this script is only how its numbers were laid out. Every part
has a 3D anchor (x to the frog's left, y up, z toward its nose) and a drawn size per view; a
view draws it at the anchor's projection about the turning point PIVOT:

* front: page (PIVOT_X + x, PIVOT_Y - y), nearer is larger z;
* right: page (PIVOT_X + z, PIVOT_Y - y), the nose to screen right, nearer is smaller x;
* back:  page (PIVOT_X - x, PIVOT_Y - y), nearer is smaller z;
* top:   page (PIVOT_X + x, PIVOT_Y + z), the nose to the bottom, nearer is larger y.

Each view's parts are written back to front by that depth, so the drawing's stacking and its
anchors agree. Closed outlines run the same way on screen in every view and start at the
matching node (the importer matches node to node); a foot drawn mirrored keeps its nodes in
order, as Flip Horizontal does, so it runs the other way round.

    .venv/bin/python samples/drawings/make_frog_svg.py   # rewrites frog.svg
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
PAGE_W, PAGE_H = 400, 320
PIVOT = (200, 170)               # page point of the model origin, shared by every view

LINE = "#1f2d16"                 # the outline color of every shape
SKIN = "#6fbf4a"
LIMB = "#5aa83c"
EYE_WHITE = "#ffffff"
PUPIL = "#16161d"
CHEEK = "#ff8fa3"
NOSTRIL = "#2e4a22"

OUTLINE = {"body": 3, "belly": 2.5, "smile": 3}    # stroke widths, px; every other shape 2
SMILE_DEPTH = 75


def fmt(v):
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


# ---------------------------------------------------------------- the character
# name: (anchor x, y, z), fill, {view: drawn size (half width, half height) or None (hidden)}
ELLIPSES = {
    "leg_l": ((72, -60, -12), LIMB, {"front": (30, 22), "right": (38, 22), "back": (30, 22), "top": (26, 30)}),
    "leg_r": ((-72, -60, -12), LIMB, {"front": (30, 22), "right": (38, 22), "back": (30, 22), "top": (26, 30)}),
    "arm_l": ((96, -22, 28), LIMB, {"front": (14, 28), "right": (13, 28), "back": (14, 28), "top": (14, 12)}),
    "arm_r": ((-96, -22, 28), LIMB, {"front": (14, 28), "right": (13, 28), "back": (14, 28), "top": (14, 12)}),
    "eye_l": ((42, 68, 30), EYE_WHITE, {"front": (24, 26), "right": (14, 26), "back": (24, 26), "top": (24, 20)}),
    "eye_r": ((-42, 68, 30), EYE_WHITE, {"front": (24, 26), "right": (14, 26), "back": (24, 26), "top": (24, 20)}),
    "pupil_l": ((46, 70, 40), PUPIL, {"front": (10, 13), "right": None, "back": None, "top": (10, 5)}),
    "pupil_r": ((-46, 70, 40), PUPIL, {"front": (10, 13), "right": (4, 12), "back": None, "top": (10, 5)}),
    "cheek_l": ((68, 8, 56), CHEEK, {"front": (14, 9), "right": None, "back": None, "top": None}),
    "cheek_r": ((-68, 8, 56), CHEEK, {"front": (14, 9), "right": (8, 9), "back": None, "top": None}),
    "nostril_l": ((9, 40, 72), NOSTRIL, {"front": (3.5, 2.5), "right": None, "back": None, "top": None}),
    "nostril_r": ((-9, 40, 72), NOSTRIL, {"front": (3.5, 2.5), "right": (2.5, 2.5), "back": None, "top": None}),
}
# The parts that sit in a labelled group holding their one ellipse (the eyes).
GROUPED = {"eye_l", "eye_r", "pupil_l", "pupil_r"}

BODY_AT = (0, 0, 0)
# The body's half sizes per view: wide and flat in front, rounder in profile, from above an oval.
BODY_SIZE = {"front": (108, 80), "right": (86, 80), "back": (108, 80), "top": (108, 86)}
BELLY_AT = (0, -24, 62)
BELLY_SIZE = {"front": (62, 44), "right": (18, 42), "back": None, "top": None}

FOOT_AT = {"foot_l": (84, -84, 32), "foot_r": (-84, -84, 32)}
# A webbed foot, its toes to screen left, about its own centre (page units, y down): the heel's
# top first, then along the top to the toes and back under the sole.
FOOT = [(20, -10), (6, -13), (-8, -10), (-20, -9), (-30, -7), (-36, -1), (-31, 3), (-37, 8),
        (-29, 11), (-18, 9), (-6, 11), (8, 11), (19, 9), (26, 3), (26, -5)]


def project(view, p):
    """A 3D point's page position and depth (bigger is nearer) in a view."""
    x, y, z = p
    px, py = PIVOT
    return {"front": ((px + x, py - y), z), "right": ((px + z, py - y), -x),
            "back": ((px - x, py - y), -z), "top": ((px + x, py + z), y)}[view]


def ellipse_nodes(cx, cy, rx, ry, count=8):
    """`count` page points round an ellipse from its top, screen left first (a closed outline)."""
    return [(cx - rx * math.sin(2 * math.pi * k / count), cy - ry * math.cos(2 * math.pi * k / count))
            for k in range(count)]


def smooth_d(points):
    """A closed Catmull-Rom path through page points (one node each)."""
    n = len(points)
    d = [f"M {fmt(points[0][0])},{fmt(points[0][1])}"]
    for i in range(n):
        a, b, c, e = points[i - 1], points[i], points[(i + 1) % n], points[(i + 2) % n]
        c1 = (b[0] + (c[0] - a[0]) / 6, b[1] + (c[1] - a[1]) / 6)
        c2 = (c[0] - (e[0] - b[0]) / 6, c[1] - (e[1] - b[1]) / 6)
        d.append(f"C {fmt(c1[0])},{fmt(c1[1])} {fmt(c2[0])},{fmt(c2[1])} {fmt(c[0])},{fmt(c[1])}")
    return " ".join(d) + " Z"


def poly_d(points, closed=True):
    d = "M " + " L ".join(f"{fmt(x)},{fmt(y)}" for x, y in points)
    return d + " Z" if closed else d


def style(fill, width, hidden=False, extra=""):
    s = f"fill:{fill};stroke:{LINE};stroke-width:{fmt(width)};stroke-linejoin:round{extra}"
    return "display:none;" + s if hidden else s


def foot_points(view, name):
    """The foot's outline on the page: toes outward in front and back, forward in profile, and
    from above pointing to the bottom. The near foot's profile and both feet from behind are
    drawn mirrored relative to the front (Flip Horizontal)."""
    (cx, cy), _ = project(view, FOOT_AT[name])
    outward_left = name == "foot_r"              # the frog's right foot is on screen left in front
    if view == "front":
        flip = not outward_left
    elif view == "back":
        flip = outward_left
    elif view == "right":
        flip = True                               # toes forward: to screen right
    else:                                         # top: toes to the bottom, turned a quarter
        return [(cx - v * 0.8 * (1 if outward_left else -1), cy - u * 0.8) for u, v in FOOT]
    return [(cx + (-u if flip else u), cy + v) for u, v in FOOT]


def smile_points(view):
    """The smile's open line, or None where it is not drawn."""
    px, py = PIVOT
    if view == "front":
        return [(px + 46 * math.cos(a), py - 30 + 12 * math.sin(a))
                for a in (math.radians(t) for t in (170, 145, 120, 90, 60, 35, 10))]
    if view == "right":
        return [(px + 50 + 30 * math.cos(a), py - 30 + 12 * math.sin(a))
                for a in (math.radians(t) for t in (120, 100, 80, 60, 40, 25, 10))]
    return None


def view_elements(view):
    """(depth, element text) of every part in one view."""
    out = []
    prefix = view[0]
    (bx, by), bd = project(view, BODY_AT)
    rx, ry = BODY_SIZE[view]
    out.append((bd, f'<path id="{prefix}-body" inkscape:label="body" style="{style(SKIN, OUTLINE["body"])}"\n'
                    f'       d="{smooth_d(ellipse_nodes(bx, by, rx, ry))}" />'))
    (cx, cy), depth = project(view, BELLY_AT)
    size = BELLY_SIZE[view]
    hidden = size is None
    rx, ry = size if size else BELLY_SIZE["front"]
    gradient = f"url(#{'front' if hidden else view}-belly)"
    out.append((depth, f'<path id="{prefix}-belly" inkscape:label="belly" '
                       f'style="{style(gradient, OUTLINE["belly"], hidden)}"\n'
                       f'       d="{smooth_d(ellipse_nodes(cx, cy, rx, ry))}" />'))
    for name, (at, color, sizes) in ELLIPSES.items():
        (cx, cy), depth = project(view, at)
        size = sizes[view]
        hidden = size is None
        rx, ry = size if size else sizes["front"]
        extra = ";fill-opacity:0.85" if name.startswith("cheek") else ""
        pid = f"{prefix}-{name.replace('_', '-')}"
        shape = (f'<ellipse id="{pid}" style="{style(color, 2, hidden, extra)}" cx="{fmt(cx)}" cy="{fmt(cy)}" '
                 f'rx="{fmt(rx)}" ry="{fmt(ry)}" />')
        if name in GROUPED:
            out.append((depth, f'<g id="{pid}-part" inkscape:label="{name}">{shape}</g>'))
        else:
            out.append((depth, shape.replace(f'id="{pid}"', f'id="{pid}" inkscape:label="{name}"')))
    for name in FOOT_AT:
        _, depth = project(view, FOOT_AT[name])
        pid = f"{prefix}-{name.replace('_', '-')}"
        out.append((depth, f'<path id="{pid}" inkscape:label="{name}" style="{style(SKIN, 2)}"\n'
                           f'       d="{poly_d(foot_points(view, name))}" />'))
    points = smile_points(view)
    _, depth = project(view, (0, 25, SMILE_DEPTH))
    hidden = points is None
    points = points or smile_points("front")
    line = (f"fill:none;stroke:{LINE};stroke-width:{OUTLINE['smile']};stroke-linecap:round;"
            f"stroke-linejoin:round")
    out.append((depth, f'<path id="{prefix}-smile" inkscape:label="smile" '
                       f'style="{"display:none;" + line if hidden else line}"\n'
                       f'       d="{poly_d(points, closed=False)}" />'))
    return out


def gradients(carried=False):
    """The belly's radial gradient per view, on shared stops through xlink:href (as Inkscape writes it).

    As drawn, the profile's gradient is one of its own: its highlight moved 8 px toward the nose, its
    radius that of the front's (not squashed with the belly). `carried`: the profile's is instead the
    front's carried along with the belly's shape (the map from the front belly's box to the profile's),
    which is what toon25d plays there (the base view's gradient is the part's, in every view).
    """
    out = ['''
    <linearGradient id="belly-stops" inkscape:collect="always">
      <stop style="stop-color:#fbfbe6;stop-opacity:1" offset="0" id="belly-stop0" />
      <stop style="stop-color:#c9dd7e;stop-opacity:1" offset="1" id="belly-stop1" />
    </linearGradient>''']
    (front_x, front_y), _ = project("front", BELLY_AT)
    for view in ("front", "right"):
        (cx, cy), _ = project(view, BELLY_AT)
        fx = cx + (8 if view == "right" else 0)
        r = BELLY_SIZE[view][1] * 1.1
        transform = ""
        if carried and view == "right":
            sx, sy = (BELLY_SIZE["right"][k] / BELLY_SIZE["front"][k] for k in (0, 1))
            transform = (f' gradientTransform="matrix({sx!r},0,0,{sy!r},{cx - sx * front_x!r},'
                         f'{cy - sy * front_y!r})"')
            cx, cy, fx, r = front_x, front_y, front_x, BELLY_SIZE["front"][1] * 1.1
        out.append(f'''
    <radialGradient inkscape:collect="always" xlink:href="#belly-stops" id="{view}-belly"
       cx="{fmt(cx)}" cy="{fmt(cy - 10)}" fx="{fmt(fx)}" fy="{fmt(cy - 10)}" r="{fmt(r)}"
       gradientUnits="userSpaceOnUse"{transform} />''')
    return "".join(out) + "\n  "


def build(carried_gradient=False):
    """The drawing's SVG text (`carried_gradient`: the profile's belly gradient as toon25d plays it,
    see `gradients`; the pixel tests compare toon25d's profile with Inkscape's rendering of that)."""
    layers = []
    for view in ("front", "right", "back", "top"):
        elements = sorted(view_elements(view), key=lambda e: e[0])      # back to front (a stable sort)
        body = "\n    ".join(text for _, text in elements)
        layers.append(f'  <g inkscape:groupmode="layer" id="layer-{view}" inkscape:label="{view}">\n'
                      f'    {body}\n  </g>')
    svg = f'''<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Hop the frog: a toon25d sample drawing (issue 20). Each view is a layer; all are stacked on one spot. -->
<svg
   width="{PAGE_W}"
   height="{PAGE_H}"
   viewBox="0 0 {PAGE_W} {PAGE_H}"
   version="1.1"
   id="svg-frog"
   data-toon25d-name="frog"
   data-toon25d-origin="{PIVOT[0]} {PIVOT[1]}"
   inkscape:version="1.2.2 (b0a8486541, 2022-12-01)"
   sodipodi:docname="frog.svg"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   xmlns:xlink="http://www.w3.org/1999/xlink"
   xmlns="http://www.w3.org/2000/svg"
   xmlns:svg="http://www.w3.org/2000/svg">
  <sodipodi:namedview
     id="namedview1"
     pagecolor="#ffffff"
     bordercolor="#666666"
     borderopacity="1.0"
     inkscape:pageshadow="2"
     inkscape:pageopacity="0.0"
     inkscape:pagecheckerboard="0"
     inkscape:document-units="px"
     showgrid="false"
     inkscape:zoom="1"
     inkscape:cx="{PAGE_W // 2}"
     inkscape:cy="{PAGE_H // 2}"
     inkscape:current-layer="layer-front" />
  <defs id="defs1">{gradients(carried_gradient)}</defs>
{chr(10).join(layers)}
</svg>
'''
    return svg


if __name__ == "__main__":
    (HERE / "frog.svg").write_text(build())
    print(HERE / "frog.svg")
