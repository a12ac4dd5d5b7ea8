"""Write the pixel tests' drawings (tests/test_drawn_pixels.py): small Inkscape drawings, one feature each.

Every drawing is one character, Bean, drawn on a 300 x 320 px page in stacked view layers about
one turning point (150, 166): page x = 150 + u, page y = 166 - v, where u is the model's x in
front, z in right, -x in back, and in top view page y = 166 + z (the nose to the bottom). Every
part is an ellipse or a path with the same nodes in every view, so the importer matches node to
node and the drawings test what they are for, not the matching.

* ``plain.svg``: plain fills in four views (front, right, back, top), the turning point left to
  the importer (the centre of the front view). Parts are stacked where their anchors say.
* ``strokes.svg``: every shape filled and outlined (3 px body, 2 px eyes and feet, round
  joins), a smile as an open path (round caps) and two brows (butt caps), front and right.
* ``gradients.svg``: a linear gradient on the body and a radial one on the belly, each view its
  own gradient that refers to shared stops through ``xlink:href`` (as Inkscape writes them).
* ``mirrored.svg``: feet that point to screen left in front and to screen right in the side
  view, mirrored as Inkscape's Flip Horizontal does: a path's nodes rewritten (so it runs the
  other way round), an ellipse given ``transform="scale(-1,1)"``.
* ``surface.svg``: a head with eye whites, pupils, a nose, a mouth and cheeks drawn on it, in
  front, right, back and top, stacked as drawn in every view (the nose and mouth sit on the
  head's middle line, where anchors alone cannot tell them from the head).
* ``no_left.svg``: front, right and back, no left view; parts paired ``_l``/``_r``.

    .venv/bin/python tests/data/drawn/make_drawn.py    # rewrites the drawings next to it
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
PAGE_W, PAGE_H = 300, 320
ORIGIN = (150, 166)            # page point every view turns about

SKIN = "#7ac74f"
DARK = "#1d2a14"
WHITE = "#ffffff"
PUPIL = "#141414"
CHEEK = "#f28ba8"
FEET = "#e8a33d"
BELLY = "#e9f5c9"
NOSE = "#c0503a"
LINE = "#22301a"


def fmt(v):
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def ellipse(pid, label, cx, cy, rx, ry, style, hidden=False, transform=None):
    """A labelled ``<ellipse>`` (page coordinates)."""
    if hidden:
        style = "display:none;" + style
    extra = f' transform="{transform}"' if transform else ""
    return (f'<ellipse id="{pid}" inkscape:label="{label}" style="{style}" cx="{fmt(cx)}" cy="{fmt(cy)}" '
            f'rx="{fmt(rx)}" ry="{fmt(ry)}"{extra} />')


def path(pid, label, nodes, style, closed=True, hidden=False):
    """A labelled polyline path through page points."""
    if hidden:
        style = "display:none;" + style
    d = "M " + " L ".join(f"{fmt(x)},{fmt(y)}" for x, y in nodes) + (" Z" if closed else "")
    return f'<path id="{pid}" inkscape:label="{label}" style="{style}" d="{d}" />'


def arc(cx, cy, rx, ry, a0, a1, count):
    """`count` page points on an elliptic arc from angle a0 to a1 (degrees, 0 = screen right, 90 = down)."""
    out = []
    for k in range(count):
        a = math.radians(a0 + (a1 - a0) * k / (count - 1))
        out.append((cx + rx * math.cos(a), cy + ry * math.sin(a)))
    return out


def fill(color, opacity=None):
    s = f"fill:{color};stroke:none"
    return s if opacity is None else s + f";fill-opacity:{opacity}"


def outlined(color, width):
    return f"fill:{color};stroke:{LINE};stroke-width:{width};stroke-linejoin:round"


def line(width, cap):
    return f"fill:none;stroke:{LINE};stroke-width:{width};stroke-linecap:{cap};stroke-linejoin:round"


def document(name, layers, root_extra="", defs=""):
    """The SVG text: `layers` is a list of (view label, [element text]) in document order."""
    body = []
    for label, elements in layers:
        inner = "\n    ".join(elements)
        body.append(f'  <g inkscape:groupmode="layer" id="layer-{label}" inkscape:label="{label}">\n'
                    f'    {inner}\n  </g>')
    layer_text = "\n".join(body)
    return f'''<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<!-- A toon25d pixel-test drawing ({name}): written by tests/data/drawn/make_drawn.py. -->
<svg
   width="{PAGE_W}"
   height="{PAGE_H}"
   viewBox="0 0 {PAGE_W} {PAGE_H}"
   version="1.1"
   id="svg-{name}"
   data-toon25d-name="{name}"{root_extra}
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   xmlns:xlink="http://www.w3.org/1999/xlink"
   xmlns="http://www.w3.org/2000/svg"
   xmlns:svg="http://www.w3.org/2000/svg">
  <defs id="defs1">{defs}</defs>
{layer_text}
</svg>
'''


ORIGIN_ATTR = f'\n   data-toon25d-origin="{ORIGIN[0]} {ORIGIN[1]}"'


# ---------------------------------------------------------------- plain: four views, fills only
def bean_views(style_of):
    """Bean's body, arms, eyes and feet in front, right, back and top, stacked as the anchors stack them.

    `style_of(name)` gives each part's style. Page coordinates; the model's z is 0 for the body,
    +46 for the eyes, +22 for the feet and -5 for the arms.
    """
    s = style_of
    front = [
        ellipse("f-arm-r", "arm_r", 72, 170, 13, 32, s("arm_r")),
        ellipse("f-arm-l", "arm_l", 228, 170, 13, 32, s("arm_l")),
        ellipse("f-body", "body", 150, 160, 75, 100, s("body")),
        ellipse("f-eye-r", "eye_r", 122, 115, 11, 15, s("eye_r")),
        ellipse("f-eye-l", "eye_l", 178, 115, 11, 15, s("eye_l")),
        ellipse("f-foot-r", "foot_r", 120, 262, 24, 10, s("foot_r")),
        ellipse("f-foot-l", "foot_l", 180, 262, 24, 10, s("foot_l")),
    ]
    right = [
        ellipse("r-eye-l", "eye_l", 190, 115, 5, 14, s("eye_l"), hidden=True),
        ellipse("r-arm-l", "arm_l", 145, 172, 11, 30, s("arm_l")),
        ellipse("r-foot-l", "foot_l", 178, 264, 28, 9, s("foot_l")),
        ellipse("r-body", "body", 150, 160, 60, 100, s("body")),
        ellipse("r-eye-r", "eye_r", 196, 115, 6, 15, s("eye_r")),
        ellipse("r-arm-r", "arm_r", 145, 170, 12, 31, s("arm_r")),
        ellipse("r-foot-r", "foot_r", 172, 263, 28, 10, s("foot_r")),
    ]
    back = [
        ellipse("b-eye-l", "eye_l", 122, 115, 11, 15, s("eye_l"), hidden=True),
        ellipse("b-eye-r", "eye_r", 178, 115, 11, 15, s("eye_r"), hidden=True),
        ellipse("b-foot-l", "foot_l", 120, 262, 24, 10, s("foot_l")),
        ellipse("b-foot-r", "foot_r", 180, 262, 24, 10, s("foot_r")),
        ellipse("b-body", "body", 150, 160, 75, 100, s("body")),
        ellipse("b-arm-l", "arm_l", 72, 170, 13, 32, s("arm_l")),
        ellipse("b-arm-r", "arm_r", 228, 170, 13, 32, s("arm_r")),
    ]
    top = [
        ellipse("t-foot-r", "foot_r", 120, 188, 24, 12, s("foot_r")),
        ellipse("t-foot-l", "foot_l", 180, 188, 24, 12, s("foot_l")),
        ellipse("t-arm-r", "arm_r", 72, 161, 13, 12, s("arm_r")),
        ellipse("t-arm-l", "arm_l", 228, 161, 13, 12, s("arm_l")),
        ellipse("t-body", "body", 150, 166, 75, 60, s("body")),
        ellipse("t-eye-r", "eye_r", 122, 212, 11, 6, s("eye_r"), hidden=True),
        ellipse("t-eye-l", "eye_l", 178, 212, 11, 6, s("eye_l"), hidden=True),
    ]
    return front, right, back, top


def plain_fill(name):
    return fill({"body": SKIN, "arm_l": DARK, "arm_r": DARK, "eye_l": PUPIL, "eye_r": PUPIL,
                 "foot_l": FEET, "foot_r": FEET}[name])


def plain():
    front, right, back, top = bean_views(plain_fill)
    return document("plain", [("front", front), ("right", right), ("back", back), ("top", top)])


# ---------------------------------------------------------------- strokes: outlines and lines
def strokes():
    def style(name):
        color = {"body": SKIN, "arm_l": SKIN, "arm_r": SKIN, "eye_l": PUPIL, "eye_r": PUPIL,
                 "foot_l": FEET, "foot_r": FEET}[name]
        return outlined(color, 3 if name == "body" else 2)

    front, right, _, _ = bean_views(style)
    front += [
        path("f-smile", "smile", arc(150, 140, 26, 16, 20, 160, 7), line(3, "round"), closed=False),
        path("f-brow-r", "brow_r", [(110, 94), (122, 90), (134, 94)], line(2.5, "butt"), closed=False),
        path("f-brow-l", "brow_l", [(166, 94), (178, 90), (190, 94)], line(2.5, "butt"), closed=False),
    ]
    right += [
        path("r-smile", "smile", arc(207, 140, 8, 14, 20, 160, 7), line(3, "round"), closed=False),
        path("r-brow-r", "brow_r", [(190, 94), (197, 90), (205, 93)], line(2.5, "butt"), closed=False),
        path("r-brow-l", "brow_l", [(186, 94), (190, 91), (194, 93)], line(2.5, "butt"), closed=False,
             hidden=True),
    ]
    return document("strokes", [("front", front), ("right", right)], ORIGIN_ATTR)


# ---------------------------------------------------------------- gradients
GRADIENT_STOPS = '''
    <linearGradient id="skin-stops" inkscape:collect="always">
      <stop style="stop-color:#a5e07a;stop-opacity:1" offset="0" id="skin-stop0" />
      <stop style="stop-color:#3f8a2a;stop-opacity:1" offset="1" id="skin-stop1" />
    </linearGradient>
    <linearGradient id="belly-stops" inkscape:collect="always">
      <stop style="stop-color:#ffffff;stop-opacity:1" offset="0" id="belly-stop0" />
      <stop style="stop-color:#d9c36a;stop-opacity:1" offset="1" id="belly-stop1" />
    </linearGradient>'''


def gradient_defs():
    """Per view: a linear gradient down the body, a radial one from the belly's upper middle."""
    out = [GRADIENT_STOPS]
    for view, (bx, bcx) in {"front": (150, 150), "right": (150, 194)}.items():
        out.append(f'''
    <linearGradient inkscape:collect="always" xlink:href="#skin-stops" id="{view}-skin"
       x1="{bx}" y1="60" x2="{bx}" y2="260" gradientUnits="userSpaceOnUse" />
    <radialGradient inkscape:collect="always" xlink:href="#belly-stops" id="{view}-belly"
       cx="{bcx}" cy="175" fx="{bcx}" fy="175" r="55" gradientUnits="userSpaceOnUse" />''')
    return "".join(out) + "\n  "


def gradients():
    def style_for(view):
        def style(name):
            if name == "body":
                return f"fill:url(#{view}-skin);stroke:none"
            return plain_fill(name)
        return style

    front, _, _, _ = bean_views(style_for("front"))
    _, right, _, _ = bean_views(style_for("right"))
    front.insert(3, ellipse("f-belly", "belly", 150, 195, 45, 52, "fill:url(#front-belly);stroke:none"))
    right.insert(4, ellipse("r-belly", "belly", 194, 195, 14, 50, "fill:url(#right-belly);stroke:none"))
    return document("gradients", [("front", front), ("right", right)], ORIGIN_ATTR, gradient_defs())


# ---------------------------------------------------------------- mirrored parts
# A boot, toe to screen left, heel to screen right (front view), about its own centre.
BOOT = [(-26, -8), (-10, -14), (14, -14), (24, -6), (24, 8), (-26, 8)]


def boot_at(cx, cy, flip):
    """The boot's nodes on the page; `flip` mirrors it as Flip Horizontal does (same nodes, the
    other way round on screen)."""
    return [(cx + (-u if flip else u), cy + v) for u, v in BOOT]


def mirrored():
    front = [
        ellipse("f-body", "body", 150, 160, 75, 100, fill(SKIN)),
        path("f-foot-r", "foot_r", boot_at(118, 262, False), fill(FEET)),
        path("f-foot-l", "foot_l", boot_at(182, 262, False), fill(FEET)),
        # An ear: an ellipse tilted toward screen left, mirrored in the side view below.
        ellipse("f-ear", "ear", 150, 70, 12, 24, fill(DARK), transform="rotate(-20,150,70)"),
    ]
    right = [
        path("r-foot-l", "foot_l", boot_at(168, 264, True), fill(FEET)),
        ellipse("r-body", "body", 150, 160, 60, 100, fill(SKIN)),
        path("r-foot-r", "foot_r", boot_at(160, 262, True), fill(FEET)),
        # Flip Horizontal of a rotated ellipse: Inkscape keeps the ellipse and writes the flip into
        # its transform (here scale(-1,1) after the rotation, so cx is negative).
        ellipse("r-ear", "ear", -150, 70, 12, 24, fill(DARK), transform="scale(-1,1) rotate(-20,-150,70)"),
    ]
    return document("mirrored", [("front", front), ("right", right)], ORIGIN_ATTR)


# ---------------------------------------------------------------- surface parts
def surface():
    """A head with a face on it: whites, pupils, nose, mouth, cheeks, each drawn over the head."""
    def face(prefix, head, whites, pupils, nose, mouth, cheeks, hidden=()):
        out = [ellipse(f"{prefix}-head", "head", *head, fill(SKIN))]
        for side, (x, y, rx, ry) in whites.items():
            out.append(ellipse(f"{prefix}-white-{side}", f"white_{side}", x, y, rx, ry, fill(WHITE),
                               hidden=f"white_{side}" in hidden))
        for side, (x, y, rx, ry) in pupils.items():
            out.append(ellipse(f"{prefix}-pupil-{side}", f"pupil_{side}", x, y, rx, ry, fill(PUPIL),
                               hidden=f"pupil_{side}" in hidden))
        for side, (x, y, rx, ry) in cheeks.items():
            out.append(ellipse(f"{prefix}-cheek-{side}", f"cheek_{side}", x, y, rx, ry, fill(CHEEK, 0.8),
                               hidden=f"cheek_{side}" in hidden))
        out.append(ellipse(f"{prefix}-mouth", "mouth", *mouth, fill(DARK), hidden="mouth" in hidden))
        out.append(ellipse(f"{prefix}-nose", "nose", *nose, fill(NOSE), hidden="nose" in hidden))
        return out

    front = face("f", (150, 160, 95, 90),
                 {"r": (115, 130, 20, 24), "l": (185, 130, 20, 24)},
                 {"r": (118, 134, 8, 11), "l": (182, 134, 8, 11)},
                 (150, 168, 10, 8), (150, 205, 26, 12),
                 {"r": (95, 185, 14, 9), "l": (205, 185, 14, 9)})
    right = face("r", (150, 160, 85, 90),
                 {"r": (212, 130, 9, 23), "l": (226, 130, 4, 20)},
                 {"r": (216, 134, 4, 11), "l": (228, 134, 2, 9)},
                 (236, 168, 6, 8), (224, 205, 9, 12),
                 {"r": (195, 185, 10, 9), "l": (230, 185, 4, 8)},
                 hidden=("white_l", "pupil_l", "cheek_l"))
    back = face("b", (150, 160, 95, 90),
                {"r": (185, 130, 20, 24), "l": (115, 130, 20, 24)},
                {"r": (182, 134, 8, 11), "l": (118, 134, 8, 11)},
                (150, 168, 10, 8), (150, 205, 26, 12),
                {"r": (205, 185, 14, 9), "l": (95, 185, 14, 9)},
                hidden=("white_r", "white_l", "pupil_r", "pupil_l", "cheek_r", "cheek_l", "mouth", "nose"))
    top = face("t", (150, 166, 95, 85),
               {"r": (115, 232, 20, 8), "l": (185, 232, 20, 8)},
               {"r": (118, 240, 8, 3), "l": (182, 240, 8, 3)},
               (150, 250, 10, 4), (150, 240, 26, 5),
               {"r": (95, 226, 14, 5), "l": (205, 226, 14, 5)},
               hidden=("cheek_r", "cheek_l", "mouth"))
    return document("surface", [("front", front), ("right", right), ("back", back), ("top", top)], ORIGIN_ATTR)


# ---------------------------------------------------------------- no left view
def no_left():
    """Front, right and back; the left side is the right one mirrored, parts paired _l/_r."""
    front, right, back, _ = bean_views(plain_fill)
    return document("no_left", [("front", front), ("right", right), ("back", back)], ORIGIN_ATTR)


DRAWINGS = {"plain": plain, "strokes": strokes, "gradients": gradients, "mirrored": mirrored,
            "surface": surface, "no_left": no_left}


def drawings():
    """{file name: SVG bytes} of every drawing."""
    return {f"{name}.svg": make().encode() for name, make in DRAWINGS.items()}


if __name__ == "__main__":
    for file_name, data in drawings().items():
        (HERE / file_name).write_bytes(data)
        print(HERE / file_name)
