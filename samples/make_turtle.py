"""Shelby the turtle: top and bottom key views (pitch +90 and -90).

A character whose top and bottom really differ from its front: from above
you see the domed shell and its scutes, the head in front (screen bottom, as
the top view has the back of the model at screen top) and four legs at the
corners; from below, the pale plastron. All six named views are key views.

Flat parts seen edge-on from the front (the rim, the plastron, the scute on
top of the dome) are drawn as thin bands in the front view and given their
true extent (``radii``) and facing, so the rig opens them out above or below.
Seen from above or below, the dome is morphed from its front outline (a
half ellipse) to the full ellipse of the shell.
"""
import numpy as np

import _meshkit as mk
import _rig

SHELL = "#5a9e4b"
SCUTE = "#3f7d36"
RIM = "#a8cf78"
SKIN = "#8fcf8a"
PLASTRON = "#f2d98b"
INK = "#1d1b22"


def shell_parts():
    dome = mk.spline_outline([(-80, -8), (-76, 14), (-58, 38), (-30, 52), (0, 56), (30, 52), (58, 38),
                              (76, 14), (80, -8), (40, -10), (0, -11), (-40, -10)])
    rim = mk.ellipse_outline(88, 5, center=(0, -12))
    plastron = mk.ellipse_outline(68, 4, center=(0, -19))
    parts = [
        _rig.Part("shell", mk.polygon_mesh(dome, triangles=300), SHELL, thickness=102),
        # Thin bands in the front drawing; their true extents open out seen from above or below.
        _rig.Part("rim", mk.polygon_mesh(rim, triangles=120), RIM, thickness=5, facing=(0, 90),
                  radii=(88, 108), depth_bias=-1.0),
        _rig.Part("plastron", mk.polygon_mesh(plastron, triangles=100), PLASTRON, thickness=4, facing=(0, -90),
                  radii=(68, 86), depth_bias=-2.0),
    ]
    hexagon = [(np.cos(a), np.sin(a)) for a in np.radians(np.arange(0, 360, 60) + 30)]
    scutes = [
        # name, center, drawing radii, facing (yaw, pitch), true radii, depth
        ("scute_top", (0, 52), (27, 4), (0, 90), (27, 30), 0.0),
        ("scute_front", (0, 34), (26, 14), (0, 40), (26, 20), 62.0),
        ("scute_back", (0, 36), (24, 5), (180, 40), (24, 20), -62.0),
        ("scute_l", (50, 28), (12, 14), (70, 35), (20, 22), 0.0),
        ("scute_r", (-50, 28), (12, 14), (-70, 35), (20, 22), 0.0),
    ]
    for name, center, (rx, ry), facing, radii, z in scutes:
        outline = mk.rounded_polygon([(center[0] + rx * c, center[1] + ry * s) for c, s in hexagon], min(rx, ry) * 0.3)
        parts.append(_rig.Part(name, mk.polygon_mesh(outline, triangles=60), SCUTE, z=z, thickness=3,
                               facing=facing, radii=radii, depth_bias=2.0))
    return parts


def head_parts():
    head = mk.spline_outline([(0, -12), (-24, -8), (-30, 10), (-22, 32), (0, 40), (22, 32), (30, 10), (24, -8)])
    eye = mk.ellipse_outline(8, 10.5)
    pupil = mk.ellipse_outline(4.2, 6)
    smile = mk.spline_outline([(-11, 0), (-5, -5), (0, -6), (5, -5), (11, 0), (5, -2.5), (0, -3), (-5, -2.5)])
    # The neck comes out from under the shell: bias -0.5 tucks it under in profile.
    parts = [_rig.Part("head", mk.polygon_mesh(head, triangles=140), SKIN, z=122, thickness=28, depth_bias=-0.5)]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"eye_{side}", mk.polygon_mesh(eye, triangles=50).moved((sign * 12, 20)), "#ffffff",
                               z=146, thickness=3, facing=(sign * 28, 20), depth_bias=1.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"pupil_{side}", mk.polygon_mesh(pupil, triangles=30).moved((sign * 11, 19)), INK,
                               z=148, thickness=2, facing=(sign * 28, 20), depth_bias=6.0))
    parts.append(_rig.Part("mouth", mk.polygon_mesh(smile, triangles=30).moved((0, 6)), "#2f5a2a", z=148,
                           thickness=2, facing=(0, -10), depth_bias=2.0))
    return parts


def leg_parts():
    leg = mk.spline_outline([(0, -26), (-15, -22), (-18, -4), (-16, 14), (-10, 24), (0, 26), (10, 24), (16, 14),
                             (18, -4), (15, -22)])
    mesh = mk.polygon_mesh(leg, triangles=80)
    out = []
    for name, x, z in (("leg_fl", 80, 62), ("leg_fr", -80, 62), ("leg_bl", 78, -62), ("leg_br", -78, -62)):
        # Legs reach up under the shell and are drawn below it and its rim in
        # every view (a bias beyond the depth of their points, |(x, z)| ~ 101):
        # where the shell is drawn thin, between key views, they still look attached.
        out.append(_rig.Part(name, mesh.moved((x, -12)), SKIN, z=z, thickness=16, depth_bias=-110.0))
    tail = mk.rounded_polygon([(-9, -8), (9, -8), (0, -24)], 3)
    out.append(_rig.Part("tail", mk.polygon_mesh(tail, triangles=30), SKIN, z=-104, thickness=16, depth_bias=-3.0))
    return out


def round_from_above(mesh):
    """A warp: the dome's front outline morphed to the full ellipse of its extents (seen from above)."""
    def warp(points):
        half = 0.5 * np.ptp(points, axis=0)
        return mk.radial_morph(points, (0.0, 0.0), mk.ellipse_radius(half[0], half[1]), points[:mesh.boundary])
    return warp


def build():
    """The turtle as a `_rig.Character`."""
    parts = shell_parts() + head_parts() + leg_parts()
    views = [_rig.named(n) for n in ("front", "right", "left", "back", "top", "bottom")]
    look = _rig.Look
    shell = next(p for p in parts if p.name == "shell").mesh
    looks = {("shell", "top"): look(warp=round_from_above(shell)),
             ("shell", "bottom"): look(warp=round_from_above(shell))}
    for view, far in (("right", "l"), ("left", "r")):
        looks[(f"eye_{far}", view)] = look(hidden=True)
        looks[(f"pupil_{far}", view)] = look(hidden=True)
    for name in ("eye_l", "eye_r", "pupil_l", "pupil_r", "mouth"):
        looks[(name, "back")] = look(hidden=True)
        looks[(name, "bottom")] = look(hidden=True)
    # Drawn about 95 units tall (the turtle is flat); written 2.2 times larger.
    return _rig.still("turtle", parts, views, looks, scale=2.2)


if __name__ == "__main__":
    _rig.main(build)
