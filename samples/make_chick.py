"""Peep the chick: the smallest key-view count, two key views (front and right).

With two key views eq. (1) still pins every part's 3D point (x from the
front, z from the side), so the chick turns plausibly all the way round; the
views far from both (the left side, the back) are extrapolations that lean
on the front drawing, as in the paper's two-view "Boy". The far eye is hidden
in the side view, so it fades out as the chick turns its right side to you
and is mostly there again on its left side (eq. 7 blends the alpha).
"""
import _meshkit as mk
import _rig

YELLOW = "#ffd43b"
ORANGE = "#f59f00"


def build():
    """The chick as a `_rig.Character`."""
    body = mk.spline_outline([(0, -60), (-42, -52), (-62, -18), (-60, 28), (-38, 66), (0, 80),
                              (38, 66), (60, 28), (62, -18), (42, -52)])
    tuft = mk.spline_outline([(-4, 72), (4, 73), (6, 86), (1, 98), (-8, 104), (-18, 101), (-10, 98), (-4, 91), (-4, 82)])
    wing = mk.spline_outline([(0, 22), (-8, 14), (-10, -6), (-4, -22), (4, -16), (8, 0), (6, 16)])
    eye = mk.ellipse_outline(7, 10)
    beak = mk.rounded_polygon([(-12, 14), (12, 14), (0, -2)], [3, 3, 4])
    foot = mk.spline_outline([(0, 6), (-7, 2), (-16, -5), (-8, -5), (-4, -9), (0, -6), (4, -9), (8, -5), (16, -5), (7, 2)])
    parts = [
        _rig.Part("body", mk.polygon_mesh(body, triangles=260), YELLOW, thickness=58),
        _rig.Part("tuft", mk.polygon_mesh(tuft, triangles=50), ORANGE, z=-4, thickness=6, depth_bias=-2.0),
        # Wings face outward: the front drawing is the wing seen nearly edge-on.
        _rig.Part("wing_l", mk.polygon_mesh(wing, triangles=60).moved((63, 0)), "#fab005", z=-2, thickness=4,
                  facing=(65, 0), radii=(14, 22), depth_bias=2.0),
        _rig.Part("wing_r", mk.polygon_mesh(mk.mirror_x(wing), triangles=60).moved((-63, 0)), "#fab005", z=-2,
                  thickness=4, facing=(-65, 0), radii=(14, 22), depth_bias=2.0),
        _rig.Part("eye_l", mk.polygon_mesh(eye, triangles=40).moved((22, 30)), "#212529", z=51, thickness=3,
                  facing=(24, 12), depth_bias=3.0),
        _rig.Part("eye_r", mk.polygon_mesh(eye, triangles=40).moved((-22, 30)), "#212529", z=51, thickness=3,
                  facing=(-24, 12), depth_bias=3.0),
        _rig.Part("beak", mk.polygon_mesh(beak, triangles=50).moved((0, 4)), ORANGE, z=60, thickness=9,
                  depth_bias=4.0),
    ]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        parts.append(_rig.Part(f"foot_{side}", mk.polygon_mesh(foot, triangles=60).moved((sign * 20, -64)), ORANGE,
                               z=14, thickness=16, depth_bias=-1.0))
    views = [_rig.named("front"), _rig.named("right")]
    looks = {
        ("eye_l", "right"): _rig.Look(hidden=True),
        # In profile the beak is drawn longer and pointier than its bulk gives.
        ("beak", "right"): _rig.Look(after=lambda p: p * [1.2, 0.9], shift=(2.0, 0.0)),
    }
    return _rig.still("chick", parts, views, looks, scale=1.3)


if __name__ == "__main__":
    _rig.main(build)
