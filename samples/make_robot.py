"""Clank the robot: a looping walking cycle (the paper's "walking cycle" model).

Two poses, each with two key views (front and right): in "left_step" the
left leg and right arm swing forward, in "right_step" the other two. The
poses loop (``"loop": true``), so time runs left_step, right_step, left_step...
and between them everything is blended linearly in time. Limbs swing rigidly
about the hip and shoulder in 3D; the front view (the base view) keeps
every part's drawing in both poses (the limbs swing along its line of sight;
later poses' base views may move, only the first pose's is held to the mesh),
so the stride shows in profile, where the far arm and leg are drawn a shade
darker (a color that changes with the view) so the swap of legs reads.
"""
import _meshkit as mk
import _rig

STEEL = "#9fb4c7"
PLATE = "#c5d3de"
JOINT = "#7f93a8"
JOINT_FAR = "#5d6f83"  # the far arm and leg in profile, shaded so the stride reads
BOOT = "#56606b"
GLOW = "#ffe066"
SWING = 24.0  # degrees a leg swings from upright
ARM_SWING = 20.0


def parts():
    """The robot's 13 parts, standing."""
    head = mk.polygon_mesh(mk.superellipse_outline(46, 34, 4.0, center=(0, 72)), triangles=220)
    body = mk.polygon_mesh(mk.superellipse_outline(42, 46, 3.2, center=(0, -4)), triangles=240)
    panel = mk.polygon_mesh(mk.rounded_polygon([(-20, -14), (20, -14), (20, 14), (-20, 14)], 6), triangles=70)
    grille = mk.polygon_mesh(mk.rounded_polygon([(-16, 46), (16, 46), (16, 54), (-16, 54)], 3.5), triangles=40)
    eye = mk.polygon_mesh(mk.ellipse_outline(11, 11), triangles=60)
    antenna = mk.Tube([(0, 104, 0), (3, 122, 0), (8, 136, 0)], [3.0, 2.6, 7.5], triangles=50)
    out = [
        _rig.Part("head", head, STEEL, thickness=40, depth_bias=3.0),
        _rig.limb("antenna", antenna, "#e25d4f", depth_bias=-2.0),
        _rig.Part("eye_l", eye.moved((18, 76)), GLOW, z=36, thickness=3, facing=(30, 4), depth_bias=4.0),
        _rig.Part("eye_r", eye.moved((-18, 76)), GLOW, z=36, thickness=3, facing=(-30, 4), depth_bias=4.0),
        _rig.Part("grille", grille, "#39424e", z=38, thickness=3, depth_bias=4.0),
        _rig.Part("body", body, PLATE, thickness=34),
        _rig.Part("panel", panel, "#f29e4c", z=34, thickness=3, depth_bias=2.0),
    ]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        arm = mk.Tube([(sign * 47, 30, 0), (sign * 53, 0, 0), (sign * 56, -36, 0)], [8.0, 7.5, 11.0], triangles=100)
        out.append(_rig.limb(f"arm_{side}", arm, JOINT, depth_bias=6.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        leg = mk.Tube([(sign * 19, -44, 0), (sign * 20, -80, 0), (sign * 20, -118, 0)], [9.0, 8.0, 8.0], triangles=90)
        out.append(_rig.limb(f"leg_{side}", leg, JOINT, depth_bias=-4.0))
    for side, sign in (("l", 1.0), ("r", -1.0)):
        boot = mk.polygon_mesh(mk.superellipse_outline(17, 10, 3.0, center=(sign * 20, -126)), triangles=70)
        out.append(_rig.Part(f"boot_{side}", boot, BOOT, z=8, thickness=25))
    return out


def stride(forward):
    """Limb motions of a pose whose `forward` ("l" or "r") leg is in front.

    Returns
    -------
    motions : dict
        Part name -> `_rig.Motion`; a positive x rotation swings a limb back.
    """
    back = "r" if forward == "l" else "l"
    hip_y, shoulder_y = -44.0, 30.0
    sign = {"l": 1.0, "r": -1.0}
    motions = {}
    for side, angle in ((forward, -SWING), (back, SWING)):
        hip = (sign[side] * 19, hip_y, 0.0)
        swing = _rig.Motion(pivot=hip, rotation=_rig.axis_rotation("x", angle))
        motions[f"leg_{side}"] = swing
        motions[f"boot_{side}"] = swing
    # Arms swing against the legs.
    for side, angle in ((forward, ARM_SWING), (back, -ARM_SWING)):
        shoulder = (sign[side] * 47, shoulder_y, 0.0)
        motions[f"arm_{side}"] = _rig.Motion(pivot=shoulder, rotation=_rig.axis_rotation("x", angle))
    return motions


def build():
    """The robot as an animated `_rig.Character`."""
    def views():
        return [_rig.named("front"), _rig.named("right")]
    looks = {("eye_l", "right"): _rig.Look(hidden=True)}
    for name in ("arm_l", "leg_l"):
        looks[(name, "right")] = _rig.Look(color=JOINT_FAR)
    looks[("boot_l", "right")] = _rig.Look(color="#3f464f")
    poses = [
        _rig.Pose("left_step", 0.0, views(), stride("l"), looks),
        _rig.Pose("right_step", 0.5, views(), stride("r"), looks),
    ]
    return _rig.animated("robot", parts(), poses, loop=True)


if __name__ == "__main__":
    _rig.main(build)
