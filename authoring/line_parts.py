"""Lines: a line part's strip (a stroke without a fill), and the outline part of a stroked fill.

A line part's centre line is resampled alike in every view and widened into a
strip (`line_art`); a filled part with a stroke gets an outline part right
after it, whose strip follows the fill's boundary in every view.
"""
import numpy as np

from toon25d.core import area_centroid, triangle_signed_areas

from .document_colors import color_text
from .drawing_records import DrawnPart, DrawnStroke
from .line_art import LINE_SPACING, line_mesh, line_plan, line_vertices, resample_line, view_line_vertices
from .import_state import ImportState
from .part_geometry import LineGeometry, PartGeometry
from .polygon_mesh import Mesh


def line_geometry(state: ImportState, base_part: DrawnPart, height: float, others: list) -> PartGeometry:
    """A line part's strip: its centre line resampled alike in every view, then widened.

    The base view fixes the samples per span between nodes (`line_plan`); a
    view with as many nodes is sampled node to node, any other by arc length.
    """
    stroke = base_part.stroke
    spacing = LINE_SPACING * height
    plans = [line_plan(pts, nodes, closed, spacing) for (pts, nodes), closed
             in zip(base_part.model_loops, base_part.closed)]
    centre = [resample_line(pts, nodes, closed, plan) for (pts, nodes), closed, plan
              in zip(base_part.model_loops, base_part.closed, plans)]
    vertices, triangles, scale = line_mesh(centre, base_part.closed, stroke.width, stroke.join, stroke.cap,
                                           stroke.miter_limit)
    mesh = Mesh(vertices, triangles, len(vertices), [np.arange(len(vertices))], [np.zeros(len(vertices))])
    g = PartGeometry(mesh, line=LineGeometry(plans, base_part.closed, stroke, scale))
    triangles = mesh.triangles
    for p, j, pose, view, part in others:
        where = state.where(pose, view, part)
        if list(part.closed) != list(base_part.closed):
            state.problem(where, f"{_describe_lines(part.closed)} here, {_describe_lines(base_part.closed)} in the "
                                 "base view (hint: draw the same subpaths, open or closed alike, in every view)",
                          part.line)
            continue
        lines = [resample_line(pts, nodes, closed, plan) for (pts, nodes), closed, plan
                 in zip(part.model_loops, part.closed, plans)]
        width = part.stroke.width if part.stroke is not None else stroke.width
        trial = line_vertices(lines, part.closed, width, stroke.join, stroke.cap, stroke.miter_limit, scale)
        if triangle_signed_areas(trial, triangles).sum() < 0:
            # Drawn the other way round (a line has no inside to say which way): run it as the base view does.
            lines = [line[::-1] if not closed else np.roll(line[::-1], 1, axis=0)
                     for line, closed in zip(lines, part.closed)]
        g.shapes[(p, j)] = view_line_vertices(lines, part.closed, width, triangles, stroke.join, stroke.cap,
                                              stroke.miter_limit, scale)
    return g


def _describe_lines(closed):
    opened = sum(1 for k in closed if not k)
    shut = len(closed) - opened
    text = [f"{opened} open line{'s' if opened != 1 else ''}"] if opened else []
    text += [f"{shut} closed line{'s' if shut != 1 else ''}"] if shut else []
    return " and ".join(text)


def line_entry(stroke: DrawnStroke, of: str = None, closed: list = None, samples: list = None) -> dict:
    """A part's ``line`` record: what `export-svg` needs to write the stroke back."""
    entry = {"of": of} if of is not None else {}
    entry.update({"width": stroke.width, "join": stroke.join, "cap": stroke.cap, "miter_limit": stroke.miter_limit})
    if closed is not None:
        entry["closed"] = [bool(k) for k in closed]
        entry["samples"] = [int(k) for k in samples]
    return entry


def outline_name(name: str) -> str:
    """The name of the outline part of a stroked part `name` (an underscore, not a space: three.js's glTF
    loader turns spaces in node names into underscores, so this is the name every engine shows)."""
    return f"{name}_outline"


def add_outlines(state: ImportState, poses: list, out_poses: list, parts: list, base_index: int, geometry: dict,
                 origin: np.ndarray) -> None:
    """Give every stroked filled part an outline part, right after it (so drawn just over it).

    The outline's vertices in every view come from its fill's vertices there
    (`line_vertices` of the fill mesh's boundary loops), so it follows the
    fill through matched, inferred and mirrored views alike; it has the fill's
    anchor (hence the same 3D anchor and depth: ties go to the later part).
    """
    base_view = poses[0].views[base_index]
    base_parts = {part.name: part for part in base_view.parts}
    names = {entry["name"] for entry in parts}
    k = 0
    while k < len(parts):
        name = parts[k]["name"]
        bp = base_parts.get(name)
        k += 1
        if bp is None or bp.stroke is None or bp.is_line:
            continue
        new = outline_name(name)
        if new in names:
            state.problem(state.where(poses[0], base_view, bp), f"its outline would be named {new!r}, the name of "
                          "another part (hint: rename that part)", bp.line)
            continue
        g = geometry[name]
        loops = list(g.mesh.loops)
        stroke = bp.stroke
        vertices, triangles, scale = line_mesh([g.mesh.vertices[loop] for loop in loops], True, stroke.width, stroke.join,
                                               "butt", stroke.miter_limit)
        mesh = Mesh(vertices, triangles, len(vertices), [np.arange(len(vertices))], [np.zeros(len(vertices))])
        og = PartGeometry(mesh, line=LineGeometry(None, [True] * len(loops), stroke, scale))
        entry = {"name": new, "color": color_text(stroke.color)}
        if "depth_bias" in parts[k - 1]:
            entry["depth_bias"] = parts[k - 1]["depth_bias"]
        entry["mesh"] = {"vertices": vertices.tolist(), "triangles": triangles.tolist()}
        entry["line"] = line_entry(stroke, of=name)
        parts.insert(k, entry)
        names.add(new)
        k += 1
        for p, (pose, out_pose) in enumerate(zip(poses, out_poses)):
            for j, (view, out_view) in enumerate(zip(pose.views, out_pose["views"])):
                fill = out_view["parts"][name]
                drawn = next((part for part in view.parts if part.name == name), None)
                shape = g.shapes[(p, j)]
                view_stroke = drawn.stroke if drawn is not None else None
                width = view_stroke.width if view_stroke is not None else stroke.width
                # A fill drawn turned over runs its loops the other way round: its strip is kept on the same side
                # of them, so it turns over with the fill (every triangle clockwise, "mirrored") and blends
                # through edge-on with it; with its sides swapped instead, each triangle would turn by up to
                # 180 degrees between the views and the outline would leave its fill there.
                side = -1.0 if fill.get("mirrored") else 1.0
                og.shapes[(p, j)] = view_line_vertices([shape[loop] for loop in loops], True, width, triangles,
                                                       stroke.join, "butt", stroke.miter_limit, scale, side)
                e = {}
                if not (p == 0 and j == base_index):
                    e["vertices"] = og.shapes[(p, j)].tolist()
                color = color_text(view_stroke.color) if view_stroke is not None else entry["color"]
                if color != entry["color"]:
                    e["color"] = color
                if side < 0:
                    e["mirrored"] = True
                if fill.get("hidden") or view_stroke is None:
                    e["hidden"] = True
                # The fill's anchor, so both have one 3D anchor (and depth).
                e["anchor"] = fill["anchor"] if "anchor" in fill else area_centroid(shape, g.mesh.triangles).tolist()
                for key in ("depth", "depth_offset"):
                    if key in fill:
                        e[key] = fill[key]
                if width != stroke.width:
                    e["line_width"] = width
                out_view["parts"][new] = e
        geometry[new] = og
