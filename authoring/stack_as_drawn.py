"""Stacking as drawn: each key view's depths moved as little as needed for overlapping parts to stack
as they are drawn (depth mode "drawn", `drawn_stacking`)."""
import graphlib
import math

import numpy as np
import shapely

from toon25d.core import area_centroid, estimate_anchors_3d, euler_to_matrix

from .drawing_records import DrawnPose
from .drawn_stacking import back_to_front, disagreeing_pairs, drawn_depths, stacking_margins
from .import_state import ImportState
from .outline_geometry import polygon_area


# Depth mode "drawn": two overlapping parts are at least this fraction of the height apart in
# depth, in a key view, in their drawn order (half a depth "order" step: enough that
# the blend of two key views that agree keeps the order, small beside a part's size).
DRAWN_GAP = 0.005


# Depth mode "drawn": shapes overlap when they share more than this fraction of the height
# squared (2.5 px^2 on a 500 px character): touching outlines do not count.
OVERLAP_AREA = 1e-5


def stack_as_drawn(state: ImportState, pose: DrawnPose, p: int, views: list, part_names: list, geometry: dict, base_parts: dict,
                   height: float) -> None:
    """Depth mode "drawn": every part's depth in every view, the anchors' moved to keep the drawn stacking.

    In each view, the depth of a part's 3D anchor (eq. (1), from its anchors
    in all the pose's views, as the solver finds it), then `drawn_depths` over
    the pairs of parts that are shown there and overlap; the difference is the
    entry's ``depth_offset``, which the solver blends with the view weights
    and adds to the anchor's depth in every view. Parts with depths given in
    the drawing (``data-toon25d-depth``) keep them and take no part in it.
    Where the anchors and the drawing disagree, one line says where.
    """
    rotations = np.array([euler_to_matrix(*v.angles) for v in pose.views])
    entries = [[views[j]["parts"][name] for name in part_names] for j in range(len(views))]
    anchors = np.array([[np.array(e["anchor"]) if "anchor" in e else
                         area_centroid(geometry[name].shapes[(p, j)], geometry[name].mesh.triangles)
                         for e, name in zip(entries[j], part_names)] for j in range(len(views))])
    anchors_3d = estimate_anchors_3d(rotations, anchors)
    bias = np.array([_bias_of(base_parts[name]) for name in part_names])
    gap = DRAWN_GAP * height
    index = {name: k for k, name in enumerate(part_names)}
    disagree = []
    # Pass 1: in each view, the pairs of shown parts that overlap, as (under, over) part indices.
    shown, over = [], []
    for j, view in enumerate(pose.views):
        # Depths given in the drawing are the artist's: kept, and left out of the stacking.
        drawn = [index[part.name] for part in view.parts
                 if not part.hidden and "depth" not in entries[j][index[part.name]]]
        shown.append(set(drawn))
        shapes = [_footprint(geometry[part_names[k]], (p, j)) for k in drawn]
        pairs = set()
        for b in range(len(drawn)):
            for a in range(b):
                if shapes[a] is not None and shapes[b] is not None and _overlap(shapes[a], shapes[b], height):
                    pairs.add((drawn[a], drawn[b]))
        over.append(pairs)
    free = [k for k, name in enumerate(part_names) if all("depth" not in entries[j][k] for j in range(len(views)))]
    # Pass 2: per view, its own pairs, and for a part it hides or leaves out (its depth there shows
    # nowhere) the order of the nearest key view that shows it over or under another: an eye drawn
    # on the head in front and hidden in profile stays on the head until it is cut.
    for j, view in enumerate(pose.views):
        anchor_z = rotations[j][2] @ anchors_3d.T + bias
        z = anchor_z.copy()
        own = sorted(over[j])
        near = sorted((i for i in range(len(views)) if i != j),
                      key=lambda i: float(np.linalg.norm(rotations[i] - rotations[j])))
        inherited = []
        for k in free:
            if k in shown[j]:
                continue
            for m in free:
                if m == k:
                    continue
                for i in near:
                    if (k, m) in over[i] or (m, k) in over[i]:
                        pair = (k, m) if (k, m) in over[i] else (m, k)
                        if pair not in over[j] and pair[::-1] not in over[j] and pair not in inherited:
                            inherited.append(pair)
                        break
        # The same pair inherited both ways round (from two views): drop it.
        inherited = [q for q in inherited if q[::-1] not in inherited]
        pairs = own + inherited
        try:
            back_to_front(len(z), pairs)
        except graphlib.CycleError:
            pairs = own  # the views disagree about a hidden part: its own view's pairs only
        pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
        later = pairs[:, 1] > pairs[:, 0]
        z = drawn_depths(z, pairs, stacking_margins(z, pairs, later, gap))
        for a, b in disagreeing_pairs(anchor_z, np.array(own, dtype=np.int64).reshape(-1, 2)):
            disagree.append(f"{part_names[b]!r} over {part_names[a]!r} in {view.name!r}")
        for k, e in enumerate(entries[j]):
            if "depth" not in e and z[k] != anchor_z[k]:
                e["depth_offset"] = float(z[k] - anchor_z[k])
    if disagree:
        shown = "; ".join(disagree[:6]) + (f" and {len(disagree) - 6} more" if len(disagree) > 6 else "")
        posed = f"pose {pose.name!r}: " if state.drawing.posed else ""
        aside = 'depth="anchors" stacks by the anchors alone'
        state.warn(f"note: {posed}stacked as drawn where the 3D anchors would stack the other way round: "
                   f"{shown} ({aside})", "import.stacked_as_drawn", hint=aside)


def _bias_of(part):
    try:
        value = float(part.data.get("depth-bias", 0.0))
    except ValueError:
        return 0.0
    return value if math.isfinite(value) else 0.0


def _footprint(g, key):
    """The part's shape in one view as a shapely geometry (its outline loops, or its strip's triangles)."""
    shape = g.shapes.get(key)
    if shape is None:
        return None
    if g.line is not None or not g.mesh.loops:
        tris = shapely.polygons(shape[g.mesh.triangles])
        return shapely.union_all(tris[shapely.area(tris) > 0])
    solid = [shapely.Polygon(shape[loop]) for loop in g.mesh.loops if polygon_area(shape[loop]) > 0]
    holes = [shapely.Polygon(shape[loop]) for loop in g.mesh.loops if polygon_area(shape[loop]) < 0]
    out = shapely.union_all([shapely.make_valid(q) for q in solid])
    if holes:
        out = out.difference(shapely.union_all([shapely.make_valid(q) for q in holes]))
    return out


def _overlap(a, b, height):
    ax0, ay0, ax1, ay1 = a.bounds
    bx0, by0, bx1, by1 = b.bounds
    if ax1 < bx0 or bx1 < ax0 or ay1 < by0 or by1 < ay0:
        return False
    return a.intersection(b).area > OVERLAP_AREA * height * height
