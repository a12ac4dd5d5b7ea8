"""Any model as an SVG drawing in the toon25d convention (Inkscape layers), for round trips.

Every view is a layer, every part a path through its boundary loops (one node
per boundary vertex), stacked back to front as the exact solver draws that key
view. Each part keeps its base mesh (``data-toon25d-mesh``) and each view its
vertices (``data-toon25d-vertices``), in page units, so an unchanged drawing
imports back to the same model and an edited outline changes only its own
part in its own view. Numbers are written with ``repr`` (exact doubles).
"""
import json
from xml.sax.saxutils import quoteattr

import numpy as np

from toon25d.core import NAMED_VIEWS, area_centroid, euler_to_matrix, model_precompute

from .boundary_loops import boundary_loops, nest_loops

MARGIN = 0.1  # of the drawing's size, around the page


def _f(x):
    return repr(float(x))


def _points(points):
    return " ".join(f"{_f(x)},{_f(y)}" for x, y in points)


def _hex(rgba):
    return "#" + "".join(f"{int(round(float(v) * 255)):02x}" for v in rgba[:3])


def _label(view):
    if view.name in NAMED_VIEWS and np.allclose(euler_to_matrix(*NAMED_VIEWS[view.name]), view.rotation, atol=1e-12):
        return view.name
    return f"{view.name} yaw={_f(view.yaw)} pitch={_f(view.pitch)} roll={_f(view.roll)}"


def _ordered_loops(vertices, triangles):
    loops = boundary_loops(triangles)
    polygons = nest_loops([vertices[l] for l in loops])
    return [loops[i] for outer, holes in polygons for i in [outer] + holes]


def export_svg(model):
    """The SVG text of a model.

    Parameters
    ----------
    model : toon25d.core.Model

    Returns
    -------
    svg : bytes
        UTF-8; the same model gives the same bytes.
    """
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

    loops = [_ordered_loops(part.vertices, part.triangles) for part in model.parts]
    solver = model_precompute(model)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           f'width="{_f(width)}" height="{_f(height)}" viewBox="0 0 {_f(width)} {_f(height)}"',
           f'     data-toon25d-name={quoteattr(model.name)} data-toon25d-origin="{_f(ox)} {_f(oy)}"'
           f' data-toon25d-alpha="{_f(model.alpha)}"'
           f' data-toon25d-parts={quoteattr(json.dumps([p.name for p in model.parts]))}'
           + (f' data-toon25d-base={quoteattr(model.base_view)}' if model.base_view != model.key_views[0].name else "")
           + (f' data-toon25d-loop="true" data-toon25d-duration="{_f(model.duration)}"' if model.loop else "")
           + ">"]
    base_pose_views = [v.name for v in model.poses[0].views]
    base_index = base_pose_views.index(model.base_view)
    for p, pose in enumerate(model.poses):
        indent = "  "
        if model.posed:
            out.append(f'  <g inkscape:groupmode="layer" id={quoteattr(_id("pose", pose.name))} '
                       f'inkscape:label={quoteattr(f"pose {pose.name} t={_f(pose.time)}")} '
                       f'data-name={quoteattr(f"pose {pose.name} t={_f(pose.time)}")}>')
            indent = "    "
        for j, view in enumerate(pose.views):
            vid = _id(pose.name if model.posed else "view", view.name)
            out.append(f'{indent}<g inkscape:groupmode="layer" id={quoteattr(vid)} '
                       f'inkscape:label={quoteattr(_label(view))} data-name={quoteattr(_label(view))}>')
            solution = solver.evaluate(view.rotation[None], time=pose.time)
            depth = solution.depths[0]
            order = np.argsort(depth, kind="stable")  # back (far) first
            for i in order:
                part = model.parts[i]
                shape = view.shapes[i]
                pts = page(shape)
                d = " ".join("M " + " L ".join(f"{_f(x)},{_f(y)}" for x, y in pts[l]) + " Z" for l in loops[i])
                color = view.colors[i]
                # A hidden part's alpha is 0 in the model; the drawing keeps the part's own (display:none hides it).
                style = f"fill:{_hex(color)};fill-opacity:{_f(part.color[3] if view.hidden[i] else color[3])}"
                if view.hidden[i]:
                    style += ";display:none"
                attrs = [f'id={quoteattr(_id(vid, part.name))}', f'inkscape:label={quoteattr(part.name)}',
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


def _id(prefix, name):
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return f"{prefix}-{safe}"
