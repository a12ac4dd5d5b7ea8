"""Wisp the ghost: key views that differ only by roll (the paper's ghost experiment).

Three key views: the front, and the camera rolled by 90 and 180 degrees. All
three see the ghost from the same direction, so eq. (1) observes no depth: the
ghost is a flat sprite, layered by a per-view "depth" given in every view.
The drawings are not just the front turned: whichever way the camera rolls,
the ghost's wavy skirt trails toward the bottom of the screen and its eyes
look down there, so the roll views carry real distortions.
"""
import _meshkit as mk
import _rig

# Ghost-white, slightly see-through: exercises straight-alpha compositing.
BODY = "#f2f5ffeb"
INK = "#2b2d42"


def body_mesh():
    """(n, 2) dome with a wavy three-lobed skirt, about 176 x 216 units."""
    outline = mk.spline_outline([
        (0, 110), (-52, 99), (-80, 62), (-88, 10), (-86, -50), (-88, -98),
        (-64, -84), (-42, -104), (-21, -86), (0, -106), (21, -86), (42, -104),
        (64, -84), (88, -98), (86, -50), (88, 10), (80, 62), (52, 99)])
    return mk.polygon_mesh(outline, triangles=240)


def build():
    """The ghost as a `_rig.Character`."""
    eye = mk.polygon_mesh(mk.ellipse_outline(13, 19), triangles=40)
    shine = mk.polygon_mesh(mk.ellipse_outline(5, 5.5), triangles=16)
    mouth = mk.polygon_mesh(mk.ellipse_outline(11, 9), triangles=30)
    parts = [
        # No key view sees depth, so the 3D anchors all have z = 0 and, seen
        # from above, the mouth would sink behind the body: a fixed layer per
        # part keeps the sprite's stacking in every view.
        _rig.Part("body", body_mesh(), BODY, layer=0.0),
        _rig.Part("eye_l", eye.moved((31, 22)), INK, layer=1.0),
        _rig.Part("eye_r", eye.moved((-31, 22)), INK, layer=1.0),
        _rig.Part("shine_l", shine.moved((35, 30)), "#ffffff", layer=2.0),
        _rig.Part("shine_r", shine.moved((-27, 30)), "#ffffff", layer=2.0),
        _rig.Part("mouth", mouth.moved((0, -24)), "#6b2d5c", layer=1.0),
    ]
    views = [_rig.named("front"), _rig.View("roll_90", roll=90.0), _rig.View("roll_180", roll=180.0)]
    look = _rig.Look
    # Screen-down is local -x at roll 90 and local +y at roll 180.
    looks = {
        ("body", "roll_90"): look(warp=lambda p: mk.shear_below(p, -10, -106, -34)),
        ("body", "roll_180"): look(warp=lambda p: mk.flare_below(mk.stretch_y_below(p, -20, -106, 0.72), -20, -106, 1.18)),
        ("mouth", "roll_90"): look(warp=lambda p: p * 1.25),
        ("mouth", "roll_180"): look(warp=lambda p: p * [1.3, 0.8]),
    }
    for side in ("l", "r"):
        looks[(f"eye_{side}", "roll_90")] = look(shift=(0, -3))
        looks[(f"eye_{side}", "roll_180")] = look(shift=(0, -3))
        looks[(f"shine_{side}", "roll_90")] = look(shift=(0, -6))
        looks[(f"shine_{side}", "roll_180")] = look(shift=(0, -6))
    return _rig.still("ghost", parts, views, looks)


if __name__ == "__main__":
    _rig.main(build)
