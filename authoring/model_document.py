"""The source-format document of a converted drawing: parts, poses, views, and the root's settings."""
import os

import numpy as np

from .document_colors import color_text, hex_color
from .import_state import ImportState
from .infer_missing import infer_missing
from .kept_meshes import parse_points
from .line_parts import add_outlines, line_entry
from .part_geometry import turned_over
from .stack_as_drawn import stack_as_drawn


# Depth mode "order": one step of stacking is this fraction of the height.
ORDER_STEP = 0.01


# Another view's gradient "differs" from the base view's where its colors at the view's vertices are
# this far from the base's at the same vertices (0..1 per channel): 5 of 255, a visible step.
GRADIENT_DIFFERS = 5.0 / 255.0


def model_document(state: ImportState, poses: list, base_index: int, part_names: list, geometry: dict,
                   origin: np.ndarray, height: float) -> dict:
    """The source-format document: parts (their meshes, colors, lines, outlines), then every pose's views
    (vertices, anchors, depths; left-out parts inferred, stacking as drawn for depth mode "drawn")."""
    base_view = poses[0].views[base_index]
    base_parts = {part.name: part for part in base_view.parts}
    parts = []
    for name in part_names:
        bp = base_parts[name]
        g = geometry[name]
        entry = {"name": name, "color": color_text(bp.color)}
        bias = bp.data.get("depth-bias")
        if bias is not None:
            value = state.number(bias, state.where(poses[0], base_view, bp), "data-toon25d-depth-bias", bp.line)
            if value is not None and value != 0:
                entry["depth_bias"] = value
        entry["mesh"] = {"vertices": g.mesh.vertices.tolist(), "triangles": g.mesh.triangles.tolist()}
        vertex_colors = _gradient_colors(state, poses, base_index, bp, g, origin)
        if vertex_colors is not None:
            entry["mesh"]["colors"] = vertex_colors
        if g.line is not None:
            entry["line"] = line_entry(g.line.stroke, closed=g.line.closed,
                                       samples=[len(k) for k in g.line.scale])
        parts.append(entry)
    out_poses = []
    for p, pose in enumerate(poses):
        views = []
        for j, view in enumerate(pose.views):
            drawn = {part.name: part for part in view.parts}
            ranks = {part.name: k for k, part in enumerate(view.parts)}
            entries = {}
            for name in part_names:
                if name in drawn:
                    entries[name] = _entry(state, pose, view, drawn[name], geometry[name].shapes[(p, j)],
                                           base_parts[name], p == 0 and j == base_index, origin)
                    if turned_over(geometry[name], (p, j)):
                        entries[name]["mirrored"] = True  # drawn flipped: the part turns over (item 5)
                else:
                    entries[name] = None  # inferred below
                if state.options.depth == "order" and name in drawn:
                    entries[name]["depth"] = ranks[name] * ORDER_STEP * height
            rot = ({"preset": view.preset} if view.preset is not None
                   else {"yaw": view.angles[0], "pitch": view.angles[1], "roll": view.angles[2]})
            views.append({"name": view.name, "rotation": rot, "parts": entries})
        infer_missing(state, pose, views, part_names, geometry, p, base_parts)
        if state.options.depth == "drawn":
            stack_as_drawn(state, pose, p, views, part_names, geometry, base_parts, height)
        out_poses.append({"name": pose.name, "time": pose.time, "views": views})
    add_outlines(state, poses, out_poses, parts, base_index, geometry, origin)
    doc = {"format": "toon25d/model", "version": 1, "name": _model_name(state)}
    if state.drawing.root.get("base") is not None:
        doc["base_view"] = state.drawing.root["base"]
    if state.drawing.root.get("alpha") is not None:
        alpha = state.number(state.drawing.root["alpha"], "<svg>", "data-toon25d-alpha")
        if alpha is not None:
            doc["alpha"] = alpha
    doc["parts"] = parts
    if state.drawing.posed:
        doc["poses"] = out_poses
        if state.drawing.root.get("loop") is not None:
            doc["loop"] = state.drawing.root["loop"].strip().lower() in ("true", "1", "yes")
        if state.drawing.root.get("duration") is not None:
            duration = state.number(state.drawing.root["duration"], "<svg>", "data-toon25d-duration")
            if duration is not None:
                doc["duration"] = duration
    else:
        doc["views"] = out_poses[0]["views"]
    return doc


def _model_name(state):
    name = state.drawing.root.get("name")
    if name:
        return name
    base = os.path.basename(state.drawing.source)
    return base[:-4] if base.lower().endswith(".svg") else (base or "drawing")


def _entry(state, pose, view, part, shape, base_part, is_base, origin):
    where = state.where(pose, view, part)
    entry = {}
    if not is_base:
        entry["vertices"] = shape.tolist()
    color = color_text(_view_color(part, base_part, shape, origin))
    if color != color_text(base_part.color):
        entry["color"] = color
    if part.hidden:
        entry["hidden"] = True
    anchor = part.data.get("anchor")
    if anchor is not None:
        try:
            point = parse_points(anchor, part.data["matrix"])[0] - origin
            entry["anchor"] = (point * [-1.0, 1.0] if part.mirrored else point).tolist()
        except (ValueError, IndexError):
            state.problem(where, f"data-toon25d-anchor={anchor!r}: expected two numbers 'X Y'", part.line)
    depth = part.data.get("depth")
    if depth is not None and state.options.depth != "order":
        value = state.number(depth, where, "data-toon25d-depth", part.line)
        if value is not None:
            entry["depth"] = value
    return entry


def _gradient_colors(state, poses, base_index, base_part, g, origin):
    """The part's vertex colors (a list of ``#rrggbb[aa]``) from its base view's gradient, or None.

    Every view plays the base view's gradient (the colors are the mesh's). One
    warning a part names the views that draw another one: a flat fill, or a
    gradient whose colors at the view's vertices differ from the base view's
    by over `GRADIENT_DIFFERS` (a gradient that moved with its shape does not).
    """
    base_colors = base_part.gradient.colors(g.mesh.vertices + origin) if base_part.gradient is not None else None
    others = []
    for p, pose in enumerate(poses):
        for j, view in enumerate(pose.views):
            if p == 0 and j == base_index:
                continue
            part = next((q for q in view.parts if q.name == base_part.name), None)
            # A view that hides the part shows none of its colors: nothing to say of them.
            if part is None or part.mirrored or part.hidden or part.is_line or (p, j) not in g.shapes:
                continue
            if base_colors is None:
                if part.gradient is not None:
                    others.append(f"{view.name!r} (a gradient, played as its mean color)")
            elif part.gradient is None:
                others.append(f"{view.name!r} (a flat color)")
            elif np.abs(part.gradient.colors(g.shapes[(p, j)] + origin) - base_colors).max() > GRADIENT_DIFFERS:
                others.append(f"{view.name!r} (another gradient)")
    if others:
        where = state.where(poses[0], poses[0].views[base_index], base_part)
        kind = "a gradient" if base_colors is not None else "a flat color"
        state.warnings.append(f"{where}: the base view fills it with {kind}, which every view plays; these views fill "
                              f"it otherwise: {', '.join(others[:8])}{' and more' if len(others) > 8 else ''} (hint: "
                              "give the part the same fill in every view)")
    if base_colors is None:
        return None
    return [hex_color(rgba) for rgba in base_colors]


def _view_color(part, base_part, shape, origin):
    """A drawn part's color in its view: white with its alpha where the base view's gradient colors the
    mesh; a gradient's mean color at the view's vertices where the base view is flat."""
    if base_part.gradient is not None:
        return np.array([1.0, 1.0, 1.0, part.color[3]])
    if part.gradient is not None and not part.is_line:
        mean = part.gradient.colors(np.asarray(shape) + origin).mean(axis=0)
        return mean * [1.0, 1.0, 1.0, part.color[3]]
    return part.color
