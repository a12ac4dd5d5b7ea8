"""Bruno the bandleader bear: the largest sample, with every kind of distortion (27 parts, 8 key views).

Every performance figure of the project is measured on this model. It has all
six named key views plus two oblique ones, realistic meshes (100 to 400
triangles per part, about 6,500 in all), and the distortions an animator
would draw:

* in profile the snout is drawn longer and the far ear is lifted so it peeks
  over the crown;
* seen from above or below, the tall hat is drawn as a round disc (a radial
  morph of its front outline), not as a squashed trapezoid;
* the back of the head is drawn darker in the back view (a color that
  changes with the view);
* the far eye and pupil are hidden in profile, and the face in the back view;
* the plume's anchor is given at its root on the hat, not computed.
"""
import numpy as np

import _meshkit as mk
import _rig

FUR = "#8b5a34"
FUR_BACK = "#6e4425"
TAN = "#dcb78f"
JACKET = "#c0392b"
TROUSERS = "#27325e"
NAVY = "#2c3e73"
GOLD = "#f0c24b"
PLUME = "#e8413c"
BLACK = "#1f1f24"
INK = "#1b1512"

HEAD_CENTER = (0.0, 50.0)
HAT_TOP_VIEWS = ("top", "bottom")


def head_parts():
    """Head, ears and face."""
    head = mk.spline_outline([(0, -6), (-42, 0), (-62, 26), (-62, 66), (-44, 96), (0, 106),
                              (44, 96), (62, 66), (62, 26), (42, 0)])
    parts = [_rig.Part("head", mk.polygon_mesh(head, triangles=380), FUR, thickness=56, depth_bias=4.0)]
    ear = mk.ellipse_outline(19, 18)
    inner = mk.ellipse_outline(10.5, 10)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"ear_{side}", mk.polygon_mesh(ear, triangles=200).moved((sign * 46, 96)),
                               FUR, z=-6, thickness=9, facing=(sign * 20, 0), depth_bias=2.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"inner_ear_{side}", mk.polygon_mesh(inner, triangles=140).moved((sign * 45, 95)),
                               TAN, z=-2, thickness=5, facing=(sign * 20, 0), depth_bias=3.0))
    muzzle = mk.polygon_mesh(mk.ellipse_outline(31, 23, center=(0, 30)), triangles=260)
    nose = mk.polygon_mesh(mk.spline_outline([(0, 34), (-9, 37), (-13, 43), (-7, 48), (0, 49), (7, 48), (13, 43), (9, 37)]),
                           triangles=120)
    smile = mk.spline_outline([(-15, 20), (-7, 13), (0, 11.5), (7, 13), (15, 20), (7, 16.5), (0, 15.5), (-7, 16.5)])
    parts += [
        _rig.Part("muzzle", muzzle, TAN, z=50, thickness=24, facing=(0, -8), depth_bias=6.0),
        _rig.Part("nose", nose, INK, z=74, thickness=8, facing=(0, -4), depth_bias=8.0),
        _rig.Part("mouth", mk.polygon_mesh(smile, triangles=120), "#6b2f2a", z=58, thickness=3,
                  facing=(0, -28), depth_bias=7.0),
    ]
    eye = mk.ellipse_outline(9.5, 12.5)
    pupil = mk.ellipse_outline(5.2, 7.2)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"eye_{side}", mk.polygon_mesh(eye, triangles=150).moved((sign * 22, 62)),
                               "#ffffff", z=49, thickness=3, facing=(sign * 24, 10), depth_bias=9.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        # Pupils sit on the eyes at nearly the same 3D point: depth_bias keeps them on top.
        parts.append(_rig.Part(f"pupil_{side}", mk.polygon_mesh(pupil, triangles=100).moved((sign * 20.5, 60.5)),
                               INK, z=51, thickness=2, facing=(sign * 24, 10), depth_bias=14.0))
    return parts


def hat_parts():
    """The shako: crown, visor and a plume anchored at its root."""
    crown = mk.rounded_polygon([(-38, 90), (38, 90), (33, 182), (-33, 182)], [4, 4, 10, 10])
    visor = mk.spline_outline([(-40, 92), (0, 86), (40, 92), (36, 98), (0, 95), (-36, 98)])
    plume = mk.spline_outline([(0, 176), (-10, 183), (-14, 198), (-9, 213), (0, 222), (9, 213), (14, 198), (10, 183)])
    return [
        # The hat covers the top of the head and the ears' roots in every view.
        _rig.Part("hat", mk.polygon_mesh(crown, triangles=380), NAVY, z=0, thickness=35, depth_bias=14.0),
        _rig.Part("visor", mk.polygon_mesh(visor, triangles=200), BLACK, z=40, thickness=18, depth_bias=15.0),
        _rig.Part("plume", mk.polygon_mesh(plume, triangles=300), PLUME, z=4, thickness=12,
                  depth_bias=13.0, pivot=(0.0, 178.0)),
    ]


def body_parts():
    """Jacket, belt, limbs, paws, boots, baton and tail."""
    jacket = mk.spline_outline([(0, 4), (-36, 2), (-54, -12), (-52, -50), (-50, -84), (-30, -100), (0, -104),
                                (30, -100), (50, -84), (52, -50), (54, -12), (36, 2)])
    belt = mk.rounded_polygon([(-53, -70), (53, -70), (53, -55), (-53, -55)], 3)
    parts = [
        _rig.Part("body", mk.polygon_mesh(jacket, triangles=380), JACKET, thickness=42),
        _rig.Part("belt", mk.polygon_mesh(belt, triangles=200), GOLD, thickness=44, depth_bias=2.0),
    ]
    # The right arm (screen left in the front view) raises the baton; the left hangs.
    arms = {
        "l": mk.Tube([(50, -2, 0), (62, -34, 4), (64, -66, 8)], [13.0, 12.0, 11.0], triangles=300),
        "r": mk.Tube([(-50, -2, 0), (-70, 16, 8), (-78, 44, 16)], [13.0, 12.0, 11.0], triangles=300),
    }
    for side in ("l", "r"):
        parts.append(_rig.limb(f"arm_{side}", arms[side], JACKET, depth_bias=8.0))
    paw = mk.ellipse_outline(13, 13.5)
    parts.append(_rig.Part("hand_l", mk.polygon_mesh(paw, triangles=200).moved((65, -76)), FUR, z=10, thickness=12,
                           depth_bias=10.0))
    parts.append(_rig.Part("hand_r", mk.polygon_mesh(paw, triangles=200).moved((-80, 54)), FUR, z=18, thickness=12,
                           depth_bias=10.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        leg = mk.Tube([(sign * 23, -86, 0), (sign * 24, -118, 1), (sign * 25, -150, 3)], [15.0, 13.5, 12.5],
                      triangles=250)
        parts.append(_rig.limb(f"leg_{side}", leg, TROUSERS, depth_bias=-20.0))
    boot = mk.spline_outline([(0, -12), (-18, -11), (-24, -2), (-18, 9), (0, 12), (18, 9), (24, -2), (18, -11)])
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"boot_{side}", mk.polygon_mesh(boot, triangles=200).moved((sign * 26, -160)),
                               BLACK, z=10, thickness=30))
    baton = mk.Tube([(-82, 58, 20), (-85, 92, 23), (-88, 128, 26)], [3.2, 3.0, 6.5], triangles=150)
    parts.append(_rig.limb("baton", baton, "#f7f1e3", depth_bias=9.0))
    tail = mk.polygon_mesh(mk.ellipse_outline(15, 14, center=(0, -84)), triangles=150)
    parts.append(_rig.Part("tail", tail, FUR, z=-46, thickness=10))
    return parts


def views():
    """Eight key views: the six named ones and two obliques."""
    return [_rig.named("front"), _rig.named("right"), _rig.named("left"), _rig.named("back"),
            _rig.named("top"), _rig.named("bottom"),
            _rig.View("front_right", yaw=45.0, pitch=15.0), _rig.View("back_left", yaw=-135.0, pitch=10.0)]


def round_from_above(mesh):
    """A warp: the hat's front outline morphed to the ellipse of its extents (a disc seen from above)."""
    def warp(points):
        half = 0.5 * np.ptp(points, axis=0)
        return mk.radial_morph(points, (0.0, 0.0), mk.ellipse_radius(half[0], half[1]), points[:mesh.boundary])
    return warp


def looks(parts):
    """Every deliberate distortion, hidden part and per-view color."""
    mesh = {p.name: p.mesh for p in parts}
    look = _rig.Look
    out = {}
    for view, sign in (("right", 1.0), ("left", -1.0)):
        # Profile: a longer snout, pushed forward.
        out[("muzzle", view)] = look(after=lambda p: p * [1.3, 1.0], shift=(sign * 6.0, 0.0))
        out[("nose", view)] = look(shift=(sign * 12.0, 0.0))
        far = "l" if view == "right" else "r"
        out[(f"ear_{far}", view)] = look(shift=(0.0, 10.0))
        out[(f"inner_ear_{far}", view)] = look(shift=(0.0, 10.0), hidden=True)
        out[(f"eye_{far}", view)] = look(hidden=True)
        out[(f"pupil_{far}", view)] = look(hidden=True)
    for view in HAT_TOP_VIEWS:
        out[("hat", view)] = look(warp=round_from_above(mesh["hat"]))
    out[("head", "back")] = look(color=FUR_BACK)
    # From below, the belt (lower than the jacket's middle) would cover the jacket: it is out of sight.
    out[("belt", "bottom")] = look(hidden=True)
    for name in ("eye_l", "eye_r", "pupil_l", "pupil_r", "muzzle", "nose", "mouth", "inner_ear_l", "inner_ear_r"):
        out[(name, "back")] = look(hidden=True)
    return out


def build():
    """The bandleader as a `_rig.Character`."""
    parts = head_parts() + hat_parts() + body_parts()
    return _rig.still("parade", parts, views(), looks(parts))


if __name__ == "__main__":
    _rig.main(build)
