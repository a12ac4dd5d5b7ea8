"""Miso the cat: a color that changes with the view, and a given anchor.

* The back of Miso's head and ears is drawn a darker orange in the back view
  (the paper's eq. 7 blends it in as the cat turns away).
* The tail's anchor is given at its root on the body rather than computed
  (the area-weighted centroid of a long curled tail lies in the air beside
  it): eq. (1) then finds the root's 3D point, and the tail swings about it.
* The far eye and pupil are hidden in profile; depth_bias keeps the slit
  pupils above the eyes.

Four key views: front, right, left, back.
"""
import _meshkit as mk
import _rig

ORANGE = "#ee8a3c"
SHIRT = "#4f7cc4"
ORANGE_BACK = "#c4621f"
WHITE = "#fff5ea"
PINK = "#f5a3b5"
INK = "#1d1b22"


def head_parts():
    head = mk.spline_outline([(0, -6), (-46, -1), (-66, 20), (-61, 56), (-40, 82), (0, 90),
                              (40, 82), (61, 56), (66, 20), (46, -1)])
    parts = [_rig.Part("head", mk.polygon_mesh(head, triangles=300), ORANGE, thickness=52, depth_bias=4.0)]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        ear = mk.rounded_polygon([(sign * 20, 80), (sign * 60, 58), (sign * 52, 128)], [5, 5, 7])
        parts.append(_rig.Part(f"ear_{side}", mk.polygon_mesh(ear, triangles=120), ORANGE, z=-8,
                               thickness=12, facing=(sign * 15, 0), depth_bias=2.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        inner = mk.rounded_polygon([(sign * 30, 80), (sign * 52, 68), (sign * 48, 112)], [4, 4, 5])
        parts.append(_rig.Part(f"inner_ear_{side}", mk.polygon_mesh(inner, triangles=60), PINK, z=-5,
                               thickness=6, facing=(sign * 15, 0), depth_bias=3.0))
    muzzle = mk.spline_outline([(0, 13), (-14, 10), (-25, 18), (-23, 30), (-11, 35), (0, 32),
                                (11, 35), (23, 30), (25, 18), (14, 10)])
    nose = mk.rounded_polygon([(-7, 38), (7, 38), (0, 30)], 2.5)
    parts += [
        _rig.Part("muzzle", mk.polygon_mesh(muzzle, triangles=110), WHITE, z=47, thickness=14,
                  facing=(0, -12), depth_bias=6.0),
        _rig.Part("nose", mk.polygon_mesh(nose, triangles=30), PINK, z=58, thickness=5, depth_bias=8.0),
    ]
    eye = mk.ellipse_outline(12.5, 15)
    pupil = mk.ellipse_outline(3.8, 11)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"eye_{side}", mk.polygon_mesh(eye, triangles=70).moved((sign * 24, 54)),
                               "#a8d65b", z=43, thickness=3, facing=(sign * 26, 8), depth_bias=9.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        # Slit pupils on the eyes: depth_bias keeps them on top where their
        # 3D points are about as deep as the eyes'.
        parts.append(_rig.Part(f"pupil_{side}", mk.polygon_mesh(pupil, triangles=40).moved((sign * 23, 54)),
                               INK, z=45, thickness=2, facing=(sign * 26, 8), depth_bias=13.0))
    return parts


def body_parts():
    body = mk.spline_outline([(0, 0), (-30, -6), (-44, -38), (-48, -76), (-34, -100), (0, -106),
                              (34, -100), (48, -76), (44, -38), (30, -6)])
    bow = mk.spline_outline([(0, -4), (-10, -1), (-22, -10), (-24, 2), (-20, 12), (-9, 5), (0, 7),
                             (9, 5), (20, 12), (24, 2), (22, -10), (10, -1)])
    parts = [
        _rig.Part("body", mk.polygon_mesh(body, triangles=240), SHIRT, thickness=38),
        _rig.Part("bow_tie", mk.polygon_mesh(bow, triangles=90).moved((0, -6)), "#d8423a", z=32, thickness=8,
                  facing=(0, 10), depth_bias=5.0),
    ]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        arm = mk.Tube([(sign * 36, -16, 0), (sign * 50, -44, 6), (sign * 52, -72, 12)], [10, 9, 10.5], triangles=110)
        parts.append(_rig.limb(f"arm_{side}", arm, ORANGE, depth_bias=6.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        leg = mk.Tube([(sign * 20, -94, 0), (sign * 21, -116, 1), (sign * 22, -134, 3)], [11, 10, 9.5], triangles=80)
        parts.append(_rig.limb(f"leg_{side}", leg, SHIRT, depth_bias=-20.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        foot = mk.spline_outline([(0, -9), (-15, -8), (-20, 0), (-14, 8), (0, 10), (14, 8), (20, 0), (15, -8)])
        parts.append(_rig.Part(f"foot_{side}", mk.polygon_mesh(foot, triangles=70).moved((sign * 23, -140)),
                               WHITE, z=8, thickness=22))
    tail = mk.Tube([(0, -82, -34), (12, -98, -56), (34, -88, -72), (50, -56, -78), (54, -22, -72), (46, 6, -60)],
                   [8.0, 8.0, 7.5, 7.0, 7.0, 7.5], triangles=160)
    # The tail's anchor is its root, given, not the centroid of the curl.
    parts.append(_rig.limb("tail", tail, ORANGE, anchor_at_root=True))
    return parts


def build():
    """The cat as a `_rig.Character`."""
    parts = head_parts() + body_parts()
    views = [_rig.named("front"), _rig.named("right"), _rig.named("left"), _rig.named("back")]
    look = _rig.Look
    looks = {}
    for name in ("head", "ear_l", "ear_r", "tail"):
        # The back of the head (and the ears and tail seen from behind) in shade.
        looks[(name, "back")] = look(color=ORANGE_BACK)
    for name in ("inner_ear_l", "inner_ear_r"):
        looks[(name, "back")] = look(hidden=True)
    for view, far in (("right", "l"), ("left", "r")):
        looks[(f"eye_{far}", view)] = look(hidden=True)
        looks[(f"pupil_{far}", view)] = look(hidden=True)
        looks[(f"inner_ear_{far}", view)] = look(hidden=True)
    return _rig.still("cat", parts, views, looks)


if __name__ == "__main__":
    _rig.main(build)
