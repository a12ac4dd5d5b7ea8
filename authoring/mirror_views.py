"""Views made by mirroring: the parts' left/right pairing, the mirrored views, their vertices.

A view can be made from another one mirrored left-right (`ImportOptions.mirror`),
and a drawing with a ``right`` view and no ``left`` one (or the other way
round) gets the missing side so when its parts pair up unambiguously
(`side_pairing`). Each mirrored part then takes its partner's vertices in the
source view, mirrored, where the base drawing is symmetric enough
(`mirror_correspondence`).
"""
from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import TYPE_CHECKING

import numpy as np

from toon25d.core import triangle_signed_areas

from .drawing_records import DrawnPart, DrawnView
from .svg_labels import PRESET_ANGLES

if TYPE_CHECKING:  # for the hints only: import_state imports this module
    from .drawn_layers import DrawnLayers
    from .import_state import ImportState

# A view made by mirroring takes its parts' vertices from their partners' mirrored (see
# `mirror_correspondence`) where the base drawing is symmetric to within this fraction of the
# height (2%: a hand-drawn front view is rarely more exact, and a part off by more is not the
# mirror image of its partner).
MIRROR_FIT = 0.02


_SIDES = (("_l", "_r"), ("_L", "_R"), (".l", ".r"), (".L", ".R"), ("-l", "-r"), ("left", "right"),
          ("Left", "Right"), ("LEFT", "RIGHT"))


def mirror_partner(name: str, names: Collection[str]) -> str:
    """The part that `name` becomes in a mirrored view: its other side, or itself.

    Parameters
    ----------
    name : str
    names : collection of str
        Every part's name.

    Returns
    -------
    partner : str
    """
    for a, b in _SIDES:
        for x, y in ((a, b), (b, a)):
            if name.endswith(x):
                other = name[: -len(x)] + y
                if other in names:
                    return other
    return name


def side_pairing(names: Sequence[str]) -> tuple:
    """Whether the parts pair up left/right unambiguously, and the pairs.

    Parameters
    ----------
    names : list of str

    Returns
    -------
    pairs : list of (str, str) or None
        The (left, right)... pairs by name endings (`mirror_partner`), or None
        when a part has a side ending without a partner (``sword_r`` and no
        ``sword_l``: its mirror image would be on the wrong side).
    unpaired : list of str
        Those parts.
    """
    names = list(names)
    pairs, unpaired, seen = [], [], set()
    for name in names:
        sided = any(name.endswith(x) for a, b in _SIDES for x in (a, b))
        partner = mirror_partner(name, names)
        if partner == name:
            if sided:
                unpaired.append(name)
            continue
        if name not in seen:
            pairs.append((name, partner))
            seen.update((name, partner))
    return (None if unpaired else pairs), unpaired


def mirror_missing_side(state: ImportState, layers: DrawnLayers) -> None:
    """A drawing with a ``right`` view and no ``left`` (or the other way round): the missing side, mirrored."""
    poses = layers.poses
    names = [v.name for v in poses[0].views]
    missing = [(src, dst) for src, dst in (("right", "left"), ("left", "right")) if src in names and dst not in names]
    if not missing:
        return
    src, dst = missing[0]
    if any(not any(v.name == src for v in pose.views) or any(v.name == dst for v in pose.views) for pose in poses):
        return  # the poses differ in their views: only an explicit mirror can say what is meant
    part_names = list(dict.fromkeys(part.name for _, _, _, _, part in layers.drawn))
    pairs, unpaired = side_pairing(part_names)
    if pairs is None:
        hint = f"draw a {dst!r} layer, or mirror=[({src!r}, {dst!r})] to mirror anyway"
        state.warn(f"note: view {dst!r} is not drawn and is not made from {src!r}: "
                   f"{', '.join(repr(n) for n in unpaired[:4])} {'has' if len(unpaired) == 1 else 'have'} "
                   f"no other-side partner (hint: {hint})", "import.mirror_unpaired", hint=hint, src=src, dst=dst)
        return
    mirror_views(state, layers, src, dst)
    shown = ", ".join(f"{a}/{b}" for a, b in pairs[:4]) + (f" and {len(pairs) - 4} more" if len(pairs) > 4 else "")
    hint = f"draw a {dst!r} layer to draw it yourself, or auto_mirror=False"
    state.warn(f"note: view {dst!r} is not drawn: made from {src!r}, mirrored"
               + (f", sides swapped ({shown})" if pairs else " (no left/right parts to swap)")
               + f" (hint: {hint})", "import.mirrored_side", hint=hint, src=src, dst=dst)


def mirror_correspondence(poses: list, base_index: int, geometry: dict, height: float) -> None:
    """In views made by mirroring, each part's vertices as the mirror image of its partner's in the source view.

    Matched from its outline alone, a mirrored view's part gets a vertex correspondence of its own,
    and a symmetric outline fits its mirror image at two starts half a turn apart: the part then
    spins or stands up on its way there (the frog's smile and feet did at yaw -45). With a base view
    from the front, the character is its own mirror image about x = 0 there: a part's base boundary
    mirrored lands on its partner's (itself, or ``eye_l`` for ``eye_r``). So vertex k of the part
    takes the place, mirrored, of the partner's nearest boundary vertex in the source view, and the
    inside follows as rigidly as it can. Where the base drawing is not symmetric enough for that (a
    mirrored boundary vertex over `MIRROR_FIT` of the height from the partner's), or the result
    would fold, the outline's own match stays.
    """
    base_view = poses[0].views[base_index]
    if tuple(base_view.angles) != (0.0, 0.0, 0.0):
        return
    flip = np.array([-1.0, 1.0])
    for p, pose in enumerate(poses):
        names = [v.name for v in pose.views]
        for j, view in enumerate(pose.views):
            if view.mirror_of is None or view.mirror_of not in names:
                continue
            src = names.index(view.mirror_of)
            part_names = [q.name for q in view.parts]
            for part in view.parts:
                g = geometry.get(part.name)
                source = geometry.get(mirror_partner(part.name, part_names))
                if g is None or source is None or (g.line is None) != (source.line is None):
                    continue
                drawn = source.shapes.get((p, src))
                if drawn is None or (p, j) not in g.shapes or (g.line is None and g.deform is None):
                    continue
                if g.line is not None:
                    # A line's strip: every vertex is on its outline, so each takes its partner's mirrored.
                    pinned, source_boundary = np.arange(len(g.mesh.vertices)), np.arange(len(source.mesh.vertices))
                else:
                    pinned = np.unique(np.concatenate(g.mesh.loops))
                    source_boundary = np.unique(np.concatenate(source.mesh.loops))
                targets = g.mesh.vertices[pinned] * flip
                gaps = np.linalg.norm(targets[:, None] - source.mesh.vertices[source_boundary][None], axis=2)
                nearest = source_boundary[np.argmin(gaps, axis=1)]
                size = float(np.linalg.norm(np.ptp(g.mesh.vertices, axis=0)))
                # The mirrored boundary lies on the partner's, point for point (not many onto a few).
                if gaps.min(axis=1).max() > min(MIRROR_FIT * height, 0.1 * size) or \
                        len(np.unique(nearest)) < 0.9 * len(nearest):
                    continue
                shape = drawn[nearest] * flip if g.line is not None else g.deform.solve(drawn[nearest] * flip)
                # A mirror image of a mirror pairing keeps the source's sense: turned over only where it is.
                side = np.sign(triangle_signed_areas(drawn, source.mesh.triangles).sum())
                areas = side * triangle_signed_areas(shape, g.mesh.triangles)
                if np.all(areas > 0):
                    g.shapes[(p, j)] = shape


def mirror_views(state: ImportState, layers: DrawnLayers, src: str, dst: str) -> None:
    """Add view `dst` to every pose: view `src` mirrored left-right about the origin, sides swapped."""
    flip = np.array([[-1.0, 0.0], [0.0, 1.0]])
    for p, pose in enumerate(layers.poses):
        names = [v.name for v in pose.views]
        pose_name = pose.name if state.drawing.posed else None
        where = f"mirror {src}:{dst}" + (f" (pose {pose.name!r})" if state.drawing.posed else "")
        if src not in names:
            state.problem(where, f"no view named {src!r} to mirror (views: {', '.join(names)})",
                          code="import.mirror_source", src=src, dst=dst, pose=pose_name)
            continue
        if dst in names:
            hint = "delete its layer, or do not mirror onto it"
            state.problem(where, f"view {dst!r} is drawn already (hint: {hint})", code="import.mirror_target",
                          hint=hint, src=src, dst=dst, pose=pose_name)
            continue
        source = pose.views[names.index(src)]
        yaw, pitch, roll = source.angles
        # The mirror image of a symmetric character seen at (yaw, pitch, roll) is what (-yaw, pitch, -roll) sees.
        angles = PRESET_ANGLES.get(dst, (-yaw, pitch, -roll))
        part_names = {part.name for view in pose.views for part in view.parts}
        view = DrawnView(dst, angles, dst if dst in PRESET_ANGLES else None, source.element, source.line,
                         mirror_of=src)
        for part in source.parts:
            data = {k: v for k, v in part.data.items() if k not in ("mesh", "vertices")}
            view.parts.append(DrawnPart(mirror_partner(part.name, part_names), part.element, part.line, part.loops,
                                        part.color, part.hidden, data, part.order,
                                        model_loops=[(pts @ flip, nodes) for pts, nodes in part.model_loops],
                                        mirrored=True, fill_rule=part.fill_rule, stroke=part.stroke,
                                        closed=part.closed))
        layers.add_view(p, view)
