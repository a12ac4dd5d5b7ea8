"""Pip the mouse: round ears that face the viewer from every angle.

The paper's anchor-distortion case. Pip's ears are round discs (billboards:
the same drawing in every view), and in each key view they are put where an
animator draws them, not where a 3D ear would be: in profile both ears sit
behind the crown, the far one peeking out further back. Eq. (1) finds each
ear a 3D point from those placements, and eq. (2) keeps the rest as per-view
distortions, so the ears stay round and frontal as the head turns.

Four key views (front, right, left, back). The far eye and pupil are hidden
in the side views; depth_bias keeps the pupils above the eyes and the face
above the head.
"""
import _meshkit as mk
import _rig

FUR = "#8c8494"
EAR = "#625b6c"
CREAM = "#f1ddd0"
SWEATER = "#e0a43a"
SHOE = "#c8463b"
INK = "#1d1b22"

HEAD = (0.0, 45.0)
EAR_FRONT = (54.0, 102.0)


def head_part():
    outline = mk.spline_outline([(0, -8), (-40, -2), (-58, 22), (-57, 60), (-38, 90), (0, 100),
                                 (38, 90), (57, 60), (58, 22), (40, -2)])
    return _rig.Part("head", mk.polygon_mesh(outline, triangles=260), FUR, thickness=54, depth_bias=4.0)


def face_parts():
    """Muzzle, nose, mouth, eyes, pupils: decals on the front of the head."""
    muzzle = mk.polygon_mesh(mk.ellipse_outline(30, 21, center=(0, 27)), triangles=110)
    nose = mk.polygon_mesh(mk.ellipse_outline(10, 7.5, center=(0, 39)), triangles=30)
    smile = mk.spline_outline([(-13, 17), (-6, 11), (0, 10), (6, 11), (13, 17), (6, 14.5), (0, 14), (-6, 14.5)])
    eye = mk.ellipse_outline(11, 16)
    pupil = mk.ellipse_outline(5.5, 8.5)
    parts = [
        # The face sits over the head (bias 4) even in profile, where its x is 0.
        _rig.Part("muzzle", muzzle, CREAM, z=46, thickness=16, facing=(0, -10), depth_bias=6.0),
        _rig.Part("nose", nose, "#e07a8a", z=66, thickness=7, facing=(0, -5), depth_bias=8.0),
        _rig.Part("mouth", mk.polygon_mesh(smile, triangles=40), "#7a2f3b", z=47, thickness=3,
                  facing=(0, -25), depth_bias=7.0),
    ]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"eye_{side}", mk.polygon_mesh(eye, triangles=70).moved((sign * 19, 61)),
                               "#ffffff", z=44, thickness=3, facing=(sign * 22, 12), depth_bias=9.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        # depth_bias keeps each pupil above its eye: in profile their 3D points
        # are nearly as deep as each other.
        parts.append(_rig.Part(f"pupil_{side}", mk.polygon_mesh(pupil, triangles=30).moved((sign * 17, 59)),
                               INK, z=47, thickness=2, facing=(sign * 22, 12), depth_bias=15.0))
    return parts


def ear_parts():
    disc = mk.polygon_mesh(mk.ellipse_outline(31, 31), triangles=120)
    # Billboards: no thickness, the same round drawing in every view.
    return [_rig.Part("ear_l", disc.moved((EAR_FRONT[0], EAR_FRONT[1])), EAR, z=-20),
            _rig.Part("ear_r", disc.moved((-EAR_FRONT[0], EAR_FRONT[1])), EAR, z=-20)]


def body_parts():
    sweater = mk.spline_outline([(0, -2), (-30, -8), (-42, -40), (-45, -78), (-32, -104), (0, -111),
                                 (32, -104), (45, -78), (42, -40), (30, -8)])
    parts = [_rig.Part("body", mk.polygon_mesh(sweater, triangles=220), SWEATER, thickness=36)]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        arm = mk.Tube([(sign * 36, -20, 0), (sign * 50, -50, 4), (sign * 55, -80, 8)], [8.5, 7.5, 11], triangles=110)
        # Arms over the body's sides from the front and the back; in profile
        # the far arm's 3D point is well behind the body.
        parts.append(_rig.limb(f"arm_{side}", arm, FUR, depth_bias=6.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        leg = mk.Tube([(sign * 18, -98, 0), (sign * 19, -120, 1), (sign * 21, -140, 3)], [9.5, 9, 8.5], triangles=80)
        # Legs tuck under the sweater in every view.
        parts.append(_rig.limb(f"leg_{side}", leg, FUR, depth_bias=-20.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        shoe = mk.spline_outline([(0, -9), (-17, -8), (-22, 0), (-15, 9), (0, 11), (15, 9), (22, 0), (17, -8)])
        parts.append(_rig.Part(f"foot_{side}", mk.polygon_mesh(shoe, triangles=80).moved((sign * 23, -146)),
                               SHOE, z=10, thickness=27))
    tail = mk.Tube([(0, -92, -30), (18, -110, -52), (44, -106, -72), (62, -86, -82), (68, -60, -78), (62, -42, -66)],
                   [5.0, 4.5, 4.0, 3.5, 3.0, 2.5], triangles=110)
    parts.append(_rig.limb("tail", tail, "#e3a0a8"))
    return parts


def build():
    """The mouse as a `_rig.Character`."""
    parts = [head_part()] + face_parts() + ear_parts() + body_parts()
    views = [_rig.named("front"), _rig.named("right"), _rig.named("left"), _rig.named("back")]
    look = _rig.Look
    looks = {
        # Profile: both ears behind the crown, the far one further back and
        # peeking out (the nose points to screen right in the right view).
        ("ear_r", "right"): look(at=(-16, 100)),
        ("ear_l", "right"): look(at=(-47, 95)),
        ("ear_l", "left"): look(at=(16, 100)),
        ("ear_r", "left"): look(at=(47, 95)),
    }
    # The far eye is hidden in profile.
    for view, far in (("right", "l"), ("left", "r")):
        looks[(f"eye_{far}", view)] = look(hidden=True)
        looks[(f"pupil_{far}", view)] = look(hidden=True)
    return _rig.still("mouse", parts, views, looks)


if __name__ == "__main__":
    _rig.main(build)
