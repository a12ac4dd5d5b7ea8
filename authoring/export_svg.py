"""Any model as an SVG drawing in the toon25d convention (Inkscape layers), for round trips.

Every view is a layer, every part a path through its boundary loops (one node
per boundary vertex), stacked back to front as the exact solver draws that key
view. Each part keeps its base mesh (``data-toon25d-mesh``) and each view its
vertices (``data-toon25d-vertices``), in page units, so an unchanged drawing
imports back to the same model and an edited outline changes only its own
part in its own view. Numbers are written with ``repr`` (exact doubles).

Names are written as they are: the model reader refuses every name the drawing could
not carry back (`toon25d.core.model_names.name_problem`). Element ids are made of the
names; where two come out the same (``a/b`` and ``a_b``), the later ones get ``-2``,
``-3``... (document order), so every id is unique and the same model gives the same ids.
"""
import json
from xml.sax.saxutils import quoteattr

import numpy as np

from toon25d.core import NAMED_VIEWS, Model, area_centroid, euler_to_matrix, model_precompute
from toon25d.core.hex_color import format_hex_color
from toon25d.core.model_names import name_problem

from .boundary_loops import boundary_loops, nest_loops
from .line_art import cap_vertex_count

MARGIN = 0.1  # of the drawing's size, around the page


def _f(x):
    return repr(float(x))


def _points(points):
    return " ".join(f"{_f(x)},{_f(y)}" for x, y in points)


def _hex(rgba):
    # SVG carries the opacity apart (fill-opacity, stroke-opacity): the color is #rrggbb.
    return format_hex_color(rgba, alpha=False)


def _label(view):
    if view.name in NAMED_VIEWS and np.allclose(euler_to_matrix(*NAMED_VIEWS[view.name]), view.rotation, atol=1e-12):
        return view.name
    return f"{view.name} yaw={_f(view.yaw)} pitch={_f(view.pitch)} roll={_f(view.roll)}"


def _ordered_loops(vertices, triangles):
    loops = boundary_loops(triangles)
    polygons = nest_loops([vertices[loop] for loop in loops])
    return [loops[i] for outer, holes in polygons for i in [outer] + holes]


def export_svg(model: Model) -> bytes:
    """The SVG text of a model.

    Parameters
    ----------
    model : toon25d.core.Model

    Returns
    -------
    svg : bytes
        UTF-8; the same model gives the same bytes.

    Raises
    ------
    ValueError
        A name the drawing cannot carry (only a `Model` built without `read_model` or
        `parse_model` has one).
    """
    _check_names(model)
    all_points = np.vstack([s for pose in model.poses for v in pose.views for s in v.shapes])
    lo, hi = all_points.min(axis=0), all_points.max(axis=0)
    size = float(max(hi - lo)) or 1.0
    pad = MARGIN * size
    width, height = float(hi[0] - lo[0] + 2 * pad), float(hi[1] - lo[1] + 2 * pad)
    # Page point of the model origin: model (x, y) is page (x + ox, oy - y).
    ox, oy = float(pad - lo[0]), float(pad + hi[1])

    def page(p):
        p = np.asarray(p, dtype=float)
        return np.stack([p[..., 0] + ox, oy - p[..., 1]], axis=-1)

    names = {part.name: i for i, part in enumerate(model.parts)}
    # Line art goes back as strokes: an outline part as its fill's stroke, a line part as a stroked path.
    outline_of = {names[part.line["of"]]: i for i, part in enumerate(model.parts)
                  if part.line is not None and part.line.get("of") in names}
    outlines = set(outline_of.values())
    loops = [None if model.parts[i].line is not None else _ordered_loops(part.vertices, part.triangles)
             for i, part in enumerate(model.parts)]
    solver = model_precompute(model)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           f'width="{_f(width)}" height="{_f(height)}" viewBox="0 0 {_f(width)} {_f(height)}"',
           f'     data-toon25d-name={quoteattr(model.name)} data-toon25d-origin="{_f(ox)} {_f(oy)}"'
           f' data-toon25d-alpha="{_f(model.alpha)}"'
           f' data-toon25d-parts={quoteattr(json.dumps([p.name for p in model.parts]))}'
           + (f' data-toon25d-base={quoteattr(model.base_view)}' if model.base_view != model.key_views[0].name else "")
           + (f' data-toon25d-loop="true" data-toon25d-duration="{_f(model.duration)}"' if model.loop else "")
           # The model's views are all there is: a missing side view is not to be mirrored on import.
           + ' data-toon25d-mirror="none"'
           + ">"]
    base_pose_views = [v.name for v in model.poses[0].views]
    base_index = base_pose_views.index(model.base_view)
    pose_ids, view_ids, part_ids = _element_ids(model)
    for p, pose in enumerate(model.poses):
        indent = "  "
        if model.posed:
            out.append(f'  <g inkscape:groupmode="layer" id={quoteattr(pose_ids[p])} '
                       f'inkscape:label={quoteattr(f"pose {pose.name} t={_f(pose.time)}")} '
                       f'data-name={quoteattr(f"pose {pose.name} t={_f(pose.time)}")}>')
            indent = "    "
        for j, view in enumerate(pose.views):
            vid = view_ids[p, j]
            out.append(f'{indent}<g inkscape:groupmode="layer" id={quoteattr(vid)} '
                       f'inkscape:label={quoteattr(_label(view))} data-name={quoteattr(_label(view))}>')
            solution = solver.evaluate(view.rotation[None], time=pose.time)
            depth = solution.depths[0]
            order = np.argsort(depth, kind="stable")  # back (far) first
            for i in order:
                part = model.parts[i]
                if i in outlines:
                    continue  # written as its fill's stroke
                shape = view.shapes[i]
                pts = page(shape)
                if part.line is not None:
                    d = _line_path(pts, part.line)
                else:
                    d = " ".join("M " + " L ".join(f"{_f(x)},{_f(y)}" for x, y in pts[loop]) + " Z" for loop in loops[i])
                color = view.colors[i]
                alpha = part.color[3] if view.hidden[i] else color[3]
                if part.vertex_colors is not None:
                    # A gradient part is written flat, in its vertices' mean color: the colors are the mesh's,
                    # and no SVG gradient holds any per-vertex colors.
                    mean = part.vertex_colors.mean(axis=0)
                    color, alpha = color[:3] * mean[:3], alpha * mean[3]
                # A hidden part's alpha is 0 in the model; the drawing keeps the part's own (display:none hides it).
                style = f"fill:{_hex(color)};fill-opacity:{_f(alpha)}"
                if part.line is not None:
                    style = "fill:none;" + _stroke_style(part, view, i, color, alpha)
                elif i in outline_of:
                    k = outline_of[i]
                    if not view.hidden[k]:
                        style += ";" + _stroke_style(model.parts[k], view, k, view.colors[k], view.colors[k][3])
                if view.hidden[i]:
                    style += ";display:none"
                attrs = [f'id={quoteattr(part_ids[p, j, i])}', f'inkscape:label={quoteattr(part.name)}',
                         f'data-name={quoteattr(part.name)}', f'style="{style}"', f'd="{d}"']
                is_base = p == 0 and j == base_index
                if is_base:
                    mesh = _points(page(part.vertices)) + ";" + " ".join(",".join(str(int(k)) for k in t)
                                                                         for t in part.triangles)
                    attrs.append(f'data-toon25d-mesh="{mesh}"')
                    if part.depth_bias != 0:
                        attrs.append(f'data-toon25d-depth-bias="{_f(part.depth_bias)}"')
                else:
                    attrs.append(f'data-toon25d-vertices="{_points(pts)}"')
                centroid = area_centroid(shape, part.triangles)
                if np.abs(view.anchors[i] - centroid).max() > 1e-9 * size:
                    ax, ay = page(view.anchors[i])
                    attrs.append(f'data-toon25d-anchor="{_f(ax)} {_f(ay)}"')
                if np.isfinite(view.depths[i]):
                    attrs.append(f'data-toon25d-depth="{_f(view.depths[i])}"')
                out.append(f"{indent}  <path " + " ".join(attrs) + "/>")
            out.append(f"{indent}</g>")
        if model.posed:
            out.append("  </g>")
    out.append("</svg>")
    return ("\n".join(out) + "\n").encode("utf-8")


def _stroke_style(part, view, i, color, alpha):
    """The SVG stroke properties of line art `part` (index `i`) in `view`."""
    line = part.line
    width = line["width"]
    if view.line_widths is not None and np.isfinite(view.line_widths[i]):
        width = float(view.line_widths[i])
    return (f"stroke:{_hex(color)};stroke-opacity:{_f(alpha)};stroke-width:{_f(width)};"
            f"stroke-linejoin:{line['join']};stroke-linecap:{line['cap']};stroke-miterlimit:{_f(line['miter_limit'])}")


def _line_path(pts, line):
    """A line part's centre lines as path data: the middle of each pair of its strip's side vertices."""
    out, base = [], 0
    for m, closed in zip(line.get("samples", []), line.get("closed", [])):
        centre = 0.5 * (pts[base:base + m] + pts[base + m:base + 2 * m])
        out.append("M " + " L ".join(f"{_f(x)},{_f(y)}" for x, y in centre) + (" Z" if closed else ""))
        base += 2 * m + (0 if closed else 2 * cap_vertex_count(line["cap"]))
    return " ".join(out)


def _check_names(model):
    """Raise ValueError for a name the drawing cannot carry back (`name_problem`)."""
    named = [("model", model.name, "name", True)]
    named += [("part", part.name, f"parts[{i}].name", True) for i, part in enumerate(model.parts)]
    for p, pose in enumerate(model.poses):
        where = f"poses[{p}]." if model.posed else ""
        if model.posed:
            named.append(("pose", pose.name, f"poses[{p}].name", True))
        named += [("view", view.name, f"{where}views[{j}].name", not model.posed) for j, view in enumerate(pose.views)]
    for kind, name, where, top_level in named:
        problem = name_problem(name, kind, top_level)
        if problem is not None:
            raise ValueError(f"{where}: {problem}")


def _id(prefix, name):
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return f"{prefix}-{safe}"


def _element_ids(model):
    """Unique ids for the pose groups, view layers and part paths, made of their names.

    Returns
    -------
    pose_ids : list of str
        By pose (used only when the model is posed).
    view_ids : dict
        ``(pose, view)`` to id.
    part_ids : dict
        ``(pose, view, part)`` to id; a part's id starts with its view's.
    """
    groups, keys = [], []
    for p, pose in enumerate(model.poses):
        if model.posed:
            groups.append(_id("pose", pose.name))
            keys.append(p)
        for j, view in enumerate(pose.views):
            groups.append(_id(pose.name if model.posed else "view", view.name))
            keys.append((p, j))
    used = set()
    unique = dict(zip(keys, _unique_ids(groups, used)))
    pose_ids = [unique.get(p) for p in range(len(model.poses))]
    view_keys = [k for k in keys if isinstance(k, tuple)]
    part_keys = [(p, j, i) for p, j in view_keys for i in range(len(model.parts))]
    paths = _unique_ids([_id(unique[p, j], model.parts[i].name) for p, j, i in part_keys], used)
    return pose_ids, {k: unique[k] for k in view_keys}, dict(zip(part_keys, paths))


def _unique_ids(natural, used):
    """`natural` ids made unique, in order: the first of each that `used` does not hold keeps it,
    the others get the first ``-2``, ``-3``... that is neither used nor another natural id.
    `used` gains every id returned."""
    reserved = set(natural)
    next_suffix = {}
    out = []
    for ident in natural:
        if ident in used:
            k = next_suffix.get(ident, 2)
            while f"{ident}-{k}" in used or f"{ident}-{k}" in reserved:
                k += 1
            next_suffix[ident] = k + 1
            ident = f"{ident}-{k}"
        used.add(ident)
        out.append(ident)
    return out
