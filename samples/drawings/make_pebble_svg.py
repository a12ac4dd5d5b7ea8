"""Write pebble.svg: Pebble the penguin as an Inkscape drawing (four stacked view layers).

The drawing is the deliverable; this script is only how its numbers were laid out.
Every shape is given in *view coordinates* (u to screen right, v = model y up) about
the model origin, then placed on the page so that every view turns about the same
page point: the centre of the front view's bounding box. u is x in the front view,
z in the right view, -z in the left view and -x in the back view.

All outlines run the same way on screen in every view (top, then screen left, bottom,
screen right) and start at the corresponding node, so the importer can match them
node to node. Mirrored views (back from front, left from right) reverse the node
order after the mirror to keep that direction.

    .venv/bin/python samples/drawings/make_pebble_svg.py   # rewrites pebble.svg
"""
import math
import pathlib

import numpy as np
from shapely.geometry import Polygon

HERE = pathlib.Path(__file__).resolve().parent
PAGE_W, PAGE_H = 600, 700
PIVOT = (300.0, 360.0)          # page point of the model origin, shared by every view
SCALE = 1.1                     # design units to page units

BODY = "#26344f"
FLIPPER = "#34476b"
TAIL = "#1b2539"
BELLY = "#fdf6e9"
EYE = "#1b1b2f"
SHINE = "#ffffff"
CHEEK = "#ff7aa2"
ORANGE = "#ff9f1c"
FEET = "#f98c1a"
RING = "#ff5d73"


# ---------------------------------------------------------------- geometry helpers
def mirror(pts):
    """Mirror a closed node list about u = 0, keeping the first node and the on-screen direction."""
    m = [(-x, y) for x, y in pts]
    return [m[0]] + m[:0:-1]


def align_start(nodes, ref):
    """The node list turned cyclically to start where it best matches `ref` (both centred).

    A mirrored outline keeps its direction on screen only by reversing its nodes, which
    moves every node but the first; the importer matches views node to node, so the
    start is chosen again to line the nodes up with the base view's (a drawn start in
    the wrong place makes the part spin between the views).
    """
    a = np.asarray(nodes, dtype=float)
    b = np.asarray(ref, dtype=float)
    a0, b0 = a - a.mean(axis=0), b - b.mean(axis=0)
    best = min(range(len(a)), key=lambda k: float(((np.roll(a0, -k, axis=0) - b0) ** 2).sum()))
    return [tuple(p) for p in np.roll(a, -best, axis=0)]


def moved(pts, d):
    return [(x + d[0], y + d[1]) for x, y in pts]


def catmull_rom(pts, tension=1.0):
    """Closed Catmull-Rom spline through pts as cubic segments (p0, c1, c2, p1)."""
    p = [np.array(q, float) for q in pts]
    n = len(p)
    segs = []
    for i in range(n):
        a, b, c, d = p[i - 1], p[i], p[(i + 1) % n], p[(i + 2) % n]
        segs.append((b, b + (c - a) * tension / 6, c - (d - b) * tension / 6, c))
    return segs


def polyline(pts):
    p = [np.array(q, float) for q in pts]
    return [(p[i], None, None, p[(i + 1) % len(p)]) for i in range(len(p))]


def ellipse_segs(cx, cy, rx, ry, ccw=True):
    """Four cubic quarter arcs from the top; ccw = top, left, bottom, right (y up)."""
    k = 4 * (math.sqrt(2) - 1) / 3
    c = np.array([cx, cy], float)
    top, left, bot, right = (c + (0, ry), c + (-rx, 0), c + (0, -ry), c + (rx, 0))
    if ccw:
        return [(top, top + (-k * rx, 0), left + (0, k * ry), left),
                (left, left + (0, -k * ry), bot + (-k * rx, 0), bot),
                (bot, bot + (k * rx, 0), right + (0, -k * ry), right),
                (right, right + (0, k * ry), top + (k * rx, 0), top)]
    return [(top, top + (k * rx, 0), right + (0, k * ry), right),
            (right, right + (0, -k * ry), bot + (k * rx, 0), bot),
            (bot, bot + (-k * rx, 0), left + (0, -k * ry), left),
            (left, left + (0, k * ry), top + (-k * rx, 0), top)]


def sample(segs, per=24):
    out = []
    for p0, c1, c2, p1 in segs:
        if c1 is None:
            out.append(p0)
            continue
        for t in np.linspace(0, 1, per, endpoint=False):
            out.append((1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t * t * c2 + t ** 3 * p1)
    return np.array(out)


def signed_area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def front_edge(segs, y, side=1):
    """The outline's extreme u (side=1: largest) at height y, from a dense sampling."""
    pts = sample(segs, 200)
    us = []
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        if (a[1] - y) * (b[1] - y) <= 0 and a[1] != b[1]:
            us.append(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
    return max(us) if side > 0 else min(us)


# ---------------------------------------------------------------- the character
class Shape:
    """One part in one view: spline/polygon subpaths or an ellipse, in view coordinates."""

    def __init__(self, kind, data, hidden=False):
        self.kind, self.data, self.hidden = kind, data, hidden

    def subpaths(self):
        if self.kind == "ellipse":
            return [ellipse_segs(*self.data)]
        return self.data


def spline(pts, hidden=False):
    return Shape("path", [catmull_rom(pts)], hidden)


def sharp(pts, hidden=False):
    return Shape("path", [polyline(pts)], hidden)


def ell(cx, cy, rx, ry, hidden=False):
    return Shape("ellipse", (cx, cy, rx, ry), hidden)


def ring(cx, cy, sx=1.0, r_out=62, r_in=28, hidden=False):
    """A swim ring facing the viewer: outer subpath anticlockwise, the hole clockwise."""
    return Shape("path", [ellipse_segs(cx, cy, r_out * sx, r_out),
                          ellipse_segs(cx, cy, r_in * sx, r_in, ccw=False)], hidden)


# Body: an egg, widest low down. Front nodes: top, then round anticlockwise.
BODY_FRONT = [(0, 222), (-98, 150), (-135, -40), (-100, -178), (0, -207), (100, -178), (135, -40), (98, 150)]
# Profile (right view, nose to screen right): a rounder chest, a flatter back.
BODY_RIGHT = [(8, 222), (-84, 152), (-110, -40), (-80, -178), (10, -207), (88, -176), (122, -40), (96, 150)]

# Belly and face mask in one white patch: two lobes round the eyes, a dip above the beak.
BELLY_FRONT = [(0, 140), (-50, 174), (-92, 118), (-80, 40), (-106, -80), (-76, -168), (0, -194),
               (76, -168), (106, -80), (80, 40), (92, 118), (50, 174)]

FLIPPER_L_FRONT = [(108, 82), (101, 20), (124, -45), (166, -90), (174, -30), (150, 48)]
FLIPPER_L_NEAR = [(2, 92), (-26, 50), (-4, -40), (44, -84), (44, -34), (32, 52)]     # left view, hanging
FLIPPER_R_FRONT = [(-108, 82), (-142, 40), (-134, -22), (-96, -62), (-94, -8), (-90, 48)]
FLIPPER_R_NEAR = [(-8, 90), (-40, 50), (14, -22), (110, -58), (76, -4), (26, 58)]    # right view, holding the ring

FOOT_FRONT = [(0, 13), (-26, 11), (-38, -2), (-28, -15), (-15, -10), (0, -18), (15, -10), (28, -15),
              (38, -2), (26, 11)]
FOOT_SIDE = [(-5, 12), (-35, 9), (-45, -2), (-32, -12), (-12, -10), (5, -14), (22, -9), (38, -13),
             (52, -2), (30, 9)]

BEAK_FRONT = [(-22, 97), (0, 58), (22, 97)]
TAIL_FRONT = [(-20, -168), (0, -200), (20, -168)]

RING_AT = (-50, -95, 135)        # model x, y, z of the swim ring's centre
RING_SIDE_SX = 0.55              # drawn narrower in profile, as if turning


def front_view():
    rx, ry, _ = RING_AT
    v = {
        "tail": sharp(TAIL_FRONT),
        "flipper_l": spline(FLIPPER_L_FRONT),
        "body": spline(BODY_FRONT),
        "belly": spline(BELLY_FRONT),
        "foot_l": spline(moved(FOOT_FRONT, (45, -214))),
        "foot_r": spline(moved(FOOT_FRONT, (-45, -214))),
        "eye_l": ell(45, 112, 15, 20), "eye_r": ell(-45, 112, 15, 20),
        "shine_l": ell(50, 120, 5.5, 5.5), "shine_r": ell(-40, 120, 5.5, 5.5),
        "cheek_l": ell(70, 70, 15, 9), "cheek_r": ell(-70, 70, 15, 9),
        "beak": sharp(BEAK_FRONT),
        "ring": ring(rx, ry),
        "flipper_r": spline(FLIPPER_R_FRONT),
    }
    return v


def right_view():
    """Profile: the character's right side (-x) is near, the nose points to screen right."""
    body = catmull_rom(BODY_RIGHT)

    def fz(y):
        """The chest's silhouette at height y."""
        return front_edge(body, y)

    belly = [(fz(140) + 2, 140), (58, 174), (24, 118), (40, 40), (26, -80), (34, -160), (fz(-186) + 1, -186),
             (fz(-150) + 2, -150), (fz(-80) + 2, -80), (fz(40) + 2, 40), (fz(95) + 2, 95), (fz(122) + 2, 122)]
    _, ry, rz = RING_AT
    v = {
        "flipper_l": spline(mirror(FLIPPER_L_NEAR)),            # far side, behind the body
        "foot_l": spline(moved(FOOT_SIDE, (84, -207))),          # far foot, peeking past the near one
        "eye_l": ell(88, 113, 8, 17, hidden=True),               # far eye: drawn, hidden
        "shine_l": ell(91, 120, 3, 3, hidden=True),
        "cheek_l": ell(104, 66, 6, 8, hidden=True),
        "tail": sharp([(-74, -140), (-140, -180), (-78, -186)]),
        "body": spline(BODY_RIGHT),
        "belly": spline(belly),
        "foot_r": spline(moved(FOOT_SIDE, (60, -215))),
        "eye_r": ell(72, 112, 13, 20),
        "shine_r": ell(76, 120, 5, 5),
        "cheek_r": ell(82, 66, 11, 9),
        "beak": sharp([(fz(100) - 5, 100), (fz(64) - 5, 64), (fz(84) + 48, 84)]),
        "ring": ring(rz, ry, RING_SIDE_SX),
        "flipper_r": spline(FLIPPER_R_NEAR),
    }
    return v


def left_view(right):
    """Left profile: the right view mirrored, near and far sides swapped, restacked."""
    fl = {}
    for name, s in right.items():
        if name == "ring":
            _, ry, rz = RING_AT
            fl[name] = ring(-rz, ry, RING_SIDE_SX)
            continue
        if s.kind == "ellipse":
            cx, cy, rx, ry = s.data
            fl[name] = ell(-cx, cy, rx, ry)
        else:
            nodes = [tuple(seg[0]) for seg in s.data[0]]
            fl[name] = (sharp if s.data[0][0][1] is None else spline)(mirror(nodes))

    def sw(n):
        """The name of the other side's part (`_l` and `_r` swapped)."""
        return n[:-1] + {"l": "r", "r": "l"}[n[-1]] if n[-2:] in ("_l", "_r") else n

    v = {}
    order = ["flipper_r", "ring", "foot_r", "eye_r", "shine_r", "cheek_r", "tail", "body", "belly",
             "foot_l", "eye_l", "shine_l", "cheek_l", "beak", "flipper_l"]
    for name in order:
        v[name] = fl[sw(name)]
    # The character is not symmetric: its left flipper hangs, its right one holds the ring.
    v["flipper_l"] = spline(FLIPPER_L_NEAR)
    v["flipper_r"] = spline(mirror(FLIPPER_R_NEAR))
    # The far side's face (now the character's right) is hidden.
    for name in ("eye_r", "shine_r", "cheek_r"):
        v[name].hidden = True
    return v


def back_view(front):
    """From behind: the front mirrored; the face hidden, the belly not drawn at all."""
    fb = {}
    for name, s in front.items():
        if name == "ring":
            rx, ry, _ = RING_AT
            fb[name] = ring(-rx, ry)
        elif s.kind == "ellipse":
            cx, cy, rx, ry = s.data
            fb[name] = ell(-cx, cy, rx, ry)
        else:
            nodes = [tuple(seg[0]) for seg in s.data[0]]
            fb[name] = (sharp if s.data[0][0][1] is None else spline)(align_start(mirror(nodes), nodes))
    tail = [(-24, -158), (0, -216), (24, -158)]
    front_tail = [tuple(seg[0]) for seg in front["tail"].data[0]]
    fb["tail"] = sharp(align_start(mirror(tail), front_tail))   # seen from behind: bigger
    v = {}
    for name in ("eye_l", "eye_r", "shine_l", "shine_r", "cheek_l", "cheek_r", "beak"):
        fb[name].hidden = True
        v[name] = fb[name]
    for name in ("ring", "flipper_r", "foot_l", "foot_r", "body", "flipper_l", "tail"):
        v[name] = fb[name]
    return v


# ---------------------------------------------------------------- checks and writing
def check(views):
    base = views["front"]
    for vname, parts in views.items():
        for name, s in parts.items():
            subs = [sample(sp) for sp in s.subpaths()]
            outer = Polygon(subs[0], [p for p in subs[1:]])
            assert outer.is_valid, (vname, name, "self-intersects")
            a = [signed_area(p) for p in subs]
            assert a[0] > 0, (vname, name, "outer outline must run anticlockwise (y up)")
            assert all(x < 0 for x in a[1:]), (vname, name, "a hole must run clockwise")
            b = base[name]
            if s.kind != "ellipse":
                assert [len(sp) for sp in s.data] == [len(sp) for sp in b.data], (vname, name, "node count")


def fmt(v):
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


def path_d(subpaths, place):
    out = []
    for sp in subpaths:
        p = place(sp[0][0])
        d = [f"M {fmt(p[0])},{fmt(p[1])}"]
        for _p0, c1, c2, p1 in sp[:-1] if sp[-1][1] is None else sp:
            q = place(p1)
            if c1 is None:
                d.append(f"L {fmt(q[0])},{fmt(q[1])}")
            else:
                a, b = place(c1), place(c2)
                d.append(f"C {fmt(a[0])},{fmt(a[1])} {fmt(b[0])},{fmt(b[1])} {fmt(q[0])},{fmt(q[1])}")
        out.append(" ".join(d) + " Z")
    return " ".join(out)


STYLE = {
    "body": BODY, "belly": BELLY, "flipper_l": FLIPPER, "flipper_r": FLIPPER, "tail": TAIL,
    "eye_l": EYE, "eye_r": EYE, "shine_l": SHINE, "shine_r": SHINE, "cheek_l": CHEEK, "cheek_r": CHEEK,
    "beak": ORANGE, "foot_l": FEET, "foot_r": FEET, "ring": RING,
}


# Line art: a cartoonist's dark outline round the big shapes (round joins, as a brush draws), none
# round the small face details. Each outline becomes a part of its own ("body outline") that turns
# and morphs with its shape.
OUTLINE = "stroke:#141a29;stroke-width:2.5;stroke-linejoin:round;stroke-linecap:round"
OUTLINED = {"body", "belly", "flipper_l", "flipper_r", "tail", "beak", "foot_l", "foot_r", "ring"}


def element(vname, name, s, place):
    stroke = OUTLINE if name in OUTLINED else "stroke:none"
    style = f"fill:{STYLE[name]};fill-opacity:{'0.6' if name.startswith('cheek') else '1'};{stroke}"
    if name == "ring":
        style += ";fill-rule:evenodd"
    if s.hidden:
        style = "display:none;" + style
    pid = f"{vname}-{name.replace('_', '-')}"
    if s.kind == "ellipse":
        cx, cy, rx, ry = s.data
        c = place((cx, cy))
        rx, ry = rx * SCALE, ry * SCALE
        # Round parts sit in a labelled group (one shape in a labelled group is that part): converting the
        # circle to a path (Inkscape's Object to Path) keeps the group's label and data-name.
        if rx == ry:
            shape = f'<circle id="{pid}" style="{style}" cx="{fmt(c[0])}" cy="{fmt(c[1])}" r="{fmt(rx)}" />'
        else:
            shape = (f'<ellipse id="{pid}" style="{style}" '
                     f'cx="{fmt(c[0])}" cy="{fmt(c[1])}" rx="{fmt(rx)}" ry="{fmt(ry)}" />')
        return f'<g id="{pid}-part" inkscape:label="{name}" data-name="{name}">{shape}</g>'
    return (f'<path id="{pid}" inkscape:label="{name}" data-name="{name}" style="{style}"\n'
            f'         d="{path_d(s.subpaths(), place)}" />')


def build():
    front = front_view()
    right = right_view()
    views = {"front": front, "right": right, "back": back_view(front), "left": left_view(right)}
    check(views)
    pts = np.vstack([sample(sp) for s in front.values() for sp in s.subpaths()])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    cx, cy = (lo + hi) / 2                          # model origin: middle of the front drawing
    shift = {"front": -cx, "back": cx, "right": 0.0, "left": 0.0}

    def placer(vname):
        return lambda p: (PIVOT[0] + SCALE * (p[0] + shift[vname]), PIVOT[1] - SCALE * (p[1] - cy))

    layers = []
    for vname, parts in views.items():
        body = "\n    ".join(element(vname, n, s, placer(vname)) for n, s in parts.items())
        layers.append(f'  <g inkscape:groupmode="layer" id="layer-{vname}" inkscape:label="{vname}" data-name="{vname}">\n'
                      f'    {body}\n  </g>')
    notes = (
        '  <g inkscape:groupmode="layer" id="layer-notes" inkscape:label="#notes" data-name="#notes">\n'
        '    <text id="notes-text" xml:space="preserve" style="font-size:13px;font-family:sans-serif;'
        'fill:#868e96" x="16" y="28">'
        '<tspan sodipodi:role="line" id="notes-line1" x="16" y="28">Pebble the penguin, four stacked views'
        ' (show one layer at a time): front, right, back, left.</tspan>'
        '<tspan sodipodi:role="line" id="notes-line2" x="16" y="46">Every view turns about the middle of the'
        ' front drawing (the cross). Layers starting with # are ignored.</tspan>'
        '<tspan sodipodi:role="line" id="notes-line3" x="16" y="64">Hole: the swim ring. Hidden: far eye,'
        ' shine, cheek in profile; the face from behind. Missing: belly from behind.</tspan></text>\n'
        f'    <path id="notes-cross" style="fill:#adb5bd" d="M {fmt(PIVOT[0] - 8)},{fmt(PIVOT[1] - 1)} '
        f'H {fmt(PIVOT[0] + 8)} V {fmt(PIVOT[1] + 1)} H {fmt(PIVOT[0] - 8)} Z M {fmt(PIVOT[0] - 1)},'
        f'{fmt(PIVOT[1] - 8)} H {fmt(PIVOT[0] + 1)} V {fmt(PIVOT[1] + 8)} H {fmt(PIVOT[0] - 1)} Z" />\n'
        '  </g>')
    svg = f'''<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- Pebble the penguin: a toon25d sample drawing. Each view is a layer; all are stacked on one spot. -->
<svg
   width="{PAGE_W}"
   height="{PAGE_H}"
   viewBox="0 0 {PAGE_W} {PAGE_H}"
   version="1.1"
   id="svg-pebble"
   data-toon25d-name="pebble"
   inkscape:version="1.2.2 (b0a8486541, 2022-12-01)"
   sodipodi:docname="pebble.svg"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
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
     inkscape:cx="300"
     inkscape:cy="350"
     inkscape:current-layer="layer-front" />
  <defs id="defs1" />
{chr(10).join(layers)}
{notes}
</svg>
'''
    (HERE / "pebble.svg").write_text(svg)
    return (cx, cy), (lo, hi)


if __name__ == "__main__":
    print(build())
