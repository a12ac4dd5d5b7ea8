"""Parts a view leaves out: hidden there, their shape and anchor inferred from the views that draw them."""
import math

import numpy as np

from toon25d.core import area_centroid, estimate_anchors_3d, euler_to_matrix

from .drawing_records import DrawnPose
from .import_state import ImportState


# A part left out of a view whose inferred anchor is this fraction of the height or more in front of the
# turning point (toward that view's camera) is on the side the view shows: likely forgotten, not covered.
FACING_DEPTH = 0.05


def infer_missing(state: ImportState, pose: DrawnPose, views: list, part_names: list, geometry: dict, p: int,
                  base_parts: dict) -> None:
    """Fill in every part a view of pose `p` leaves out: hidden there, its anchor where its 3D anchor
    (from the views that draw it) projects, its shape the nearest drawn view's, turned by the
    difference of the views' rolls; each one is recorded as an `InferredPart`."""
    rotations = [euler_to_matrix(*v.angles) for v in pose.views]
    ys = np.concatenate([pts[:, 1] for part in base_parts.values() for pts, _ in part.model_loops])
    height = float(ys.max() - ys.min()) or 1.0
    for name in part_names:
        missing = [j for j, v in enumerate(views) if v["parts"][name] is None]
        if not missing:
            continue
        g = geometry[name]
        present = [j for j in range(len(views)) if j not in missing]
        anchors = {}
        for j in present:
            e = views[j]["parts"][name]
            anchors[j] = np.array(e["anchor"]) if "anchor" in e else area_centroid(g.shapes[(p, j)], g.mesh.triangles)
        anchor_3d = estimate_anchors_3d(np.array([rotations[j] for j in present]),
                                        np.array([[anchors[j]] for j in present]))[0]
        for j in missing:
            near = min(present, key=lambda k: float(np.linalg.norm(rotations[k] - rotations[j])))
            target = (rotations[j] @ anchor_3d)[:2]
            roll = math.radians(pose.views[j].angles[2] - pose.views[near].angles[2])
            rot = np.array([[math.cos(roll), -math.sin(roll)], [math.sin(roll), math.cos(roll)]])
            src = g.shapes[(p, near)]
            center = area_centroid(src, g.mesh.triangles)
            shape = (src - center) @ rot.T + target
            g.shapes[(p, j)] = shape
            entry = {"vertices": shape.tolist(), "hidden": True}
            near_entry = views[near]["parts"][name]
            if near_entry.get("mirrored"):
                entry["mirrored"] = True  # a turned copy of a shape turned over is turned over too
            if "color" in near_entry:
                entry["color"] = near_entry["color"]
            if "depth" in near_entry:
                entry["depth"] = near_entry["depth"]
            views[j]["parts"][name] = entry
            # Camera z grows toward the viewer: a part whose 3D anchor sits well in front of the turning
            # point in this view is on the side that faces it, where it would be seen.
            nearer = float((rotations[j] @ anchor_3d)[2]) / height
            left_out = InferredPart(pose.views[j].name, name, pose.name if state.drawing.posed else None,
                                    pose.views[near].name, nearer > FACING_DEPTH, pose.views[j].mirror_of)
            state.inferred.append(left_out)
            if left_out.likely_forgotten:
                state.warnings.append(f"{left_out.where()} leaves out part {name!r}, though its place (from the views "
                                      f"that draw it) is {100 * nearer:.0f}% of the height in front of the turning "
                                      f"point, on the side that faces this view: hidden there, shaped as in view "
                                      f"{left_out.shape_view!r} (hint: draw it in layer {left_out.view!r}, or draw it "
                                      "there with display:none if it is covered on purpose)")


class InferredPart(tuple):
    """A part left out of a view (hidden there, its shape and anchor inferred): ``(view, part)`` as a
    tuple, with where its shape came from.

    Attributes
    ----------
    view, part : str
    pose : str or None
        The pose's name in a posed drawing, else None.
    shape_view : str
        The drawn view (of the same pose) whose shape it takes.
    facing : bool
        Whether its anchor lies on the side that faces the view (`FACING_DEPTH`).
    mirror_of : str or None
        The drawn view that this view is made from, mirrored, where the drawing has no such layer.
    """

    def __new__(cls, view, part, pose, shape_view, facing, mirror_of=None):
        self = super().__new__(cls, (view, part))
        self.pose, self.shape_view, self.facing, self.mirror_of = pose, shape_view, bool(facing), mirror_of
        return self

    @property
    def likely_forgotten(self) -> bool:
        """Left out on the side the view faces, of a drawn view (a mirrored one follows its source's warning)."""
        return self.facing and self.mirror_of is None

    @property
    def view(self) -> str:
        """The view's name."""
        return self[0]

    @property
    def part(self) -> str:
        """The part's name."""
        return self[1]

    def where(self) -> str:
        """``view 'back'``, ``pose 'walk' > view 'back'`` in a posed drawing, ``view 'left' (mirrored from
        'right')`` for a view made by mirroring."""
        mirrored = f" (mirrored from {self.mirror_of!r})" if self.mirror_of is not None else ""
        return (f"pose {self.pose!r} > " if self.pose is not None else "") + f"view {self.view!r}{mirrored}"
