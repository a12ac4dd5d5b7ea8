"""Matching a view's drawing of a part onto the part's mesh, as drawn or turned over.

Every view but the base view is laid onto the base mesh (`match_outline`).
Which way round a drawing reads decides whether the part turns over between
the views: drawn mirrored (Flip Horizontal), a mirrored view's part whose
source reads so, a view facing away (a volume seen from behind, not a part
turning over) and the element's ``data-toon25d-mirrored`` each have a rule
here.
"""
from dataclasses import dataclass

import numpy as np

from toon25d.core import euler_to_matrix

from .drawing_records import DrawnPart, DrawnPose, DrawnView
from .import_state import ImportState
from .kept_meshes import parse_points, same_loops
from .match_outline import (MatchError, loop_node_count, match_outline, mirror_evidence, mirror_loops,
                            start_node_offset)
from .outline_nesting import (all_clockwise, describe_structure, drawn_loops, part_structure, reversed_loops,
                              simple_loops)
from .part_geometry import PartGeometry

# The code of the problem of an outline that cannot be laid onto the mesh without flipping triangles
# (a finer mesh may follow it: `part_meshes.mesh_part`).
FLIPS = "import.outline_flips"


def match_view(state: ImportState, g: PartGeometry, part: DrawnPart, origin: np.ndarray, height: float, pose: DrawnPose,
               view: DrawnView, key: tuple) -> None:
    """Lay part `part`'s drawing in one view onto its mesh: ``g.shapes[key]``, or a located problem.

    A view's kept vertices (``data-toon25d-vertices``) that still fit its outline are taken as
    they are; else the outline is matched (`match_outline`) as drawn or turned over, as it reads
    (`_reads_mirrored`, facing away, ``data-toon25d-mirrored``), and the other reading is tried
    where only it lays the mesh down without a flip.
    """
    where = state.where(pose, view, part)
    loops = part.model_loops
    rule = part.fill_rule
    if not simple_loops(state, where, part.line, loops, rule):
        return
    drawn = drawn_loops(state, part)
    g.drawn[key] = loops
    kept = part.data.get("vertices")
    if kept is not None:
        try:
            vertices = parse_points(kept, part.data["matrix"]) - origin
            same_size = len(vertices) == len(g.mesh.vertices)
            # A kept shape turned over runs its boundary the other way round.
            as_kept = reversed_loops(drawn) if same_size and all_clockwise(vertices, g.mesh.triangles) else drawn
            if same_size and same_loops(g.mesh, as_kept, vertices, height):
                g.shapes[key] = vertices
                return
        except (ValueError, KeyError):
            pass
    base_structure = g.structure
    if part_structure(state, part) != base_structure:
        state.problem(where, f"the outline has {describe_structure(part_structure(state, part))} here but "
                             f"{describe_structure(base_structure)} in the base view (hint: draw the same outlines and "
                             "holes in every view)", part.line)
        return
    # Drawn mirrored (Flip Horizontal): matched onto the mirrored mesh, every triangle turned over alike.
    # A mirrored view's part (its source partner mirrored) is read the same way: the mirror image of a
    # turned-over foot is a turned-over foot; its nodes run backwards, so it is matched by arc length.
    turned = _reads_mirrored(state, g, pose, part, drawn)
    by_arc_length = part.mirrored
    if turned and _faces_away(state, view) and not _turned_in_profile(state, g, pose, view, part.name):
        # Seen from behind every outline is the mirror image of the front's: a volume, not a part turning
        # over. Matched as drawn, by arc length (its mirrored nodes run backwards), with no start warning.
        # A part already turned over in a view that does not face away (a foot flipped in profile) stays
        # turned over behind, else it would spin half a turn between that view and this one.
        turned, by_arc_length = False, True
    forced = _forced_reading(state, where, part)
    if forced is not None:
        turned, by_arc_length = forced, part.mirrored
    if not part.mirrored and not by_arc_length:
        # The start is checked in the reading's own frame: a mirrored outline against the mirrored base.
        for (pts, nodes), idx, params in zip(mirror_loops(drawn) if turned else drawn, g.mesh.loops, g.mesh.loop_params):
            if int(nodes.sum()) == loop_node_count(params):
                off = start_node_offset(g.mesh.vertices[idx], params, pts, nodes)
                if off:
                    mirrored = (" (the outline is drawn mirrored, so counted from the node that mirrors the base "
                                "view's first one)" if turned else "")
                    state.warnings.append(f"{where} (line {part.line}): the outline seems to start {off} node"
                                          f"{'s' if off != 1 else ''} along from where the base view's "
                                          f"starts{mirrored}, so the part will spin between the views (hint: start "
                                          "the path at the matching node)")
                    break
    try:
        # A mirrored view's outline's nodes run backwards: match it by arc length, not node to node.
        g.shapes[key] = match_outline(g.mesh, drawn, g.deform, by_arc_length=by_arc_length, mirrored=turned)
        return
    except MatchError as e:
        failed = e
    if not part.mirrored and forced is None:
        # The other reading, where only it lays the mesh down without a flip (a foot turned the other
        # way that the shape alone did not tell): taken, and said.
        try:
            g.shapes[key] = match_outline(g.mesh, drawn, g.deform, mirrored=not turned)
            state.warnings.append(f"{where} (line {part.line}): the outline could only be laid onto the part's mesh "
                                  + ("as drawn, not mirrored" if turned else "mirrored: the part turns over (through "
                                     "edge-on) between this view and the base view")
                                  + " (hint: if it should not, draw it as the base view's outline is drawn)")
            return
        except MatchError:
            pass
    state.problem(where, _flip_message(state, g, part, drawn, failed, turned), part.line, FLIPS)


# Flipped triangles a match error names the drawn nodes near (the nearest first).
FLIP_NODES_SHOWN = 4


def _flip_message(state, g, part, drawn, error, turned):
    """Why a view's outline cannot be laid onto the mesh: the drawn nodes near the flipped triangles,
    in the drawing's own coordinates (page units, y down, as Inkscape shows them), and what to change."""
    tri = g.mesh.triangles[error.flipped]
    centers = error.vertices[tri].mean(axis=1)  # (k, 2) model units, where the best attempt put them
    nodes = np.vstack([pts[marks] for pts, marks in drawn])
    distance = np.linalg.norm(centers[:, None, :] - nodes[None, :, :], axis=2)  # (k, nodes)
    if part.mirrored:
        nodes = nodes * [-1.0, 1.0]  # a mirrored view's outline: named where it is drawn, in its source view
    nearest = np.unique(distance.argmin(axis=1))
    # The nodes nearest to most flipped triangles first: where the outline bends too hard.
    votes = np.bincount(distance.argmin(axis=1), minlength=len(nodes))[nearest]
    shown = nearest[np.argsort(-votes, kind="stable")][:FLIP_NODES_SHOWN]
    # Back to the drawing's own coordinates (page units, y down), as Inkscape's node toolbar shows them.
    at = ", ".join(f"({nodes[k, 0] + state.origin[0]:.1f}, {-(nodes[k, 1] + state.origin[1]):.1f})" for k in shown)
    more = f" and {len(nearest) - len(shown)} more" if len(nearest) > len(shown) else ""
    node_word = "node" if len(nearest) == 1 else "nodes"
    reading = " (read as drawn mirrored: the base view's outline turned over)" if turned else ""
    return (f"the outline cannot be laid onto the part's mesh{reading} without flipping {len(error.flipped)} of "
            f"{len(g.mesh.triangles)} triangles, near the {node_word} at x, y = {at}{more} (hint: move those nodes "
            "so the outline bends less there, or draw it with the base view's nodes: as many, the same one first)")


def _forced_reading(state, where, part):
    """The element's ``data-toon25d-mirrored`` ("true": turned over, "false": as drawn), or None."""
    text = part.data.get("mirrored")
    if text is None:
        return None
    word = text.strip().lower()
    if word in ("true", "yes", "1"):
        return True
    if word in ("false", "no", "0"):
        return False
    state.problem(where, f"data-toon25d-mirrored={text!r}: expected true or false", part.line)
    return None


def _reads_mirrored(state, g, pose, part, drawn):
    """Whether a view's drawn loops read as the base mesh mirrored (`mirror_evidence`), before the
    facing-away and ``data-toon25d-mirrored`` rules.

    A mirrored view's part reads turned over where its source element does in the source view (against
    the source part's base drawing) and the two parts' base drawings are each other's mirror images: the
    mirror of a foot turned over in the right view is the other foot turned over in the left one. A part
    mirrored onto itself (no side) comes back as drawn (turned over twice). Its own nodes cannot tell
    (mirroring runs them backwards: a mirrored ellipse starts on its other side).
    """
    if not part.mirrored:
        return bool(mirror_evidence(g.mesh, drawn, _flipped_against_base(state, part)).mirrored)
    source_view = next((v for v in pose.views if v.mirror_of is None and any(q.element is part.element
                                                                             for q in v.parts)), None)
    source = None if source_view is None else next(q for q in source_view.parts if q.element is part.element)
    base = state.base_view()
    source_base = None if source is None else next((q for q in base.parts if q.name == source.name), None)
    if source_base is None or source_base.model_loops is None or source.model_loops is None \
            or source.name == part.name:
        return False
    if part_structure(state, source) != part_structure(state, source_base):
        return False
    as_mesh = _loops_as_mesh(drawn_loops(state, source_base))
    source_drawn = drawn_loops(state, source)
    if not mirror_evidence(as_mesh, source_drawn, _flipped_against_base(state, source)).mirrored:
        return False
    # The partners' base drawings, mirror images of each other (a symmetric character)?
    if part_structure(state, source_base) != g.structure:
        return False
    partner_drawn = drawn_loops(state, source_base)
    own_base = next((q for q in base.parts if q.name == part.name), None)
    flipped = (own_base is not None and "matrix" in own_base.data and "matrix" in source_base.data
               and np.linalg.det(own_base.data["matrix"][:, :2]) * np.linalg.det(source_base.data["matrix"][:, :2]) < 0)
    return bool(mirror_evidence(g.mesh, partner_drawn, flipped).mirrored)


@dataclass
class _LoopsMesh:
    """Drawn loops standing in for a mesh where only its boundary is read (`mirror_evidence`)."""

    vertices: np.ndarray
    loops: list
    loop_params: list


def _loops_as_mesh(drawn):
    """Drawn (points, nodes) loops as a `_LoopsMesh`: a point's parameter is its node's index, plus a half
    between nodes (whole numbers at the nodes, as `Mesh.loop_params`)."""
    vertices, loops, params, start = [], [], [], 0
    for pts, nodes in drawn:
        nodes = np.asarray(nodes, dtype=bool).copy()
        nodes[0] = True
        index = np.cumsum(nodes) - 1
        vertices.append(np.asarray(pts, dtype=float))
        loops.append(np.arange(start, start + len(pts)))
        params.append(index + np.where(nodes, 0.0, 0.5))
        start += len(pts)
    return _LoopsMesh(np.vstack(vertices), loops, params)


def _turned_in_profile(state, g, pose, view, name):
    """Whether part `name` reads turned over in some other view of the pose that neither is the base view
    nor faces away (a profile, the top): its outline's own reading, or its ``data-toon25d-mirrored``."""
    base = state.base_view()
    base_structure = g.structure
    for other in pose.views:
        if other is view or other.name == base.name or _faces_away(state, other):
            continue
        for part in other.parts:
            if part.name != name:
                continue
            forced = part.data.get("mirrored")
            if forced is not None:
                # Its own view reports a bad value; here only a clear yes counts.
                if forced.strip().lower() in ("true", "yes", "1"):
                    return True
                continue
            if part_structure(state, part) != base_structure:
                continue  # refused in its own view
            if _reads_mirrored(state, g, pose, part, drawn_loops(state, part)):
                return True
    return False


def _faces_away(state, view):
    """Whether a view sees the base view's picture plane from behind (its x axis on screen reversed)."""
    base = state.base_view()
    relative = euler_to_matrix(*view.angles) @ euler_to_matrix(*base.angles).T
    # The base plane's x and y axes as the view sees them: a negative determinant is the plane's back.
    return bool(np.linalg.det(relative[:2, :2]) < -1e-9)


def _flipped_against_base(state, part):
    """Whether the element's transform flips it where the base view's drawing of the part does not
    (a mirrored view's part: its source element's transform, then the view's mirror)."""
    base = state.base_view()
    base_part = next((q for q in base.parts if q.name == part.name), None)
    if base_part is None or "matrix" not in part.data or "matrix" not in base_part.data:
        return False
    mirror = -1.0 if part.mirrored else 1.0
    return bool(mirror * np.linalg.det(part.data["matrix"][:, :2]) * np.linalg.det(base_part.data["matrix"][:, :2])
                < 0)
