"""Meshing every part from its base view's drawing, and matching every view's drawing onto it.

A part's mesh comes from its base view's outline (`outline_mesh`, holes
allowed), or from the ``data-toon25d-mesh`` that `export-svg` kept on it; a
line part's is its stroke's strip (`line_parts`). Every other view is matched
onto the mesh (`match_view`); with the default edge length, a part is meshed
again finer while a view's boundary strays from its drawing.
"""
import math
from typing import Optional

import numpy as np

from .arap_deform import arap_deform_precompute
from .drawing_records import DrawnPart
from .drawn_layers import DrawnLayers
from .import_state import ImportState
from .kept_meshes import kept_mesh, same_loops
from .line_parts import line_geometry
from .match_outline import MatchError, match_outline
from .match_view import FLIPS, match_view
from .outline_nesting import mesh_structure, organize_loops, part_structure, simple_loops
from .outline_geometry import polygon_area
from .part_geometry import PartGeometry, outline_distance
from .polygon_mesh import Mesh, MeshingError, estimate_mesh_vertices, outline_mesh

# Default meshing refines a part until its boundary is this close to the drawn
# outline (a fraction of the height): half the 0.5% a key view may differ from
# its drawing, so matched views (whose boundaries are as fine) stay inside it.
OUTLINE_TOLERANCE = 0.0025


# A part with a radial gradient is meshed with edges at most this fraction of the gradient's
# radius: drawn linearly across each triangle, a 40-unit cheek's gradient was 20 of 255 off on
# the default mesh, 5 of 255 with edges a fifth of its radius.
RADIAL_EDGE = 0.2


def mesh_parts(state: ImportState, layers: DrawnLayers) -> dict:
    """Every part's geometry, in the parts' order: its mesh and its vertices in every view.

    Stops at the first part over the model's vertex limit (every part after it would be over
    too: one problem says it); a part with problems is left out, its problems recorded.

    Returns
    -------
    geometry : dict
        Part name -> PartGeometry, for the parts done.
    """
    geometry = {}
    base_parts = {part.name: part for part in layers.base_view.parts}
    state.limit_vertices(sum(len(pose.views) for pose in layers.poses))
    for name in layers.part_names:
        g = mesh_part(state, layers, name, base_parts[name])
        if state.over_limit:
            return geometry
        if g is not None:
            geometry[name] = g
            state.vertices += len(g.mesh.vertices)
    return geometry


def mesh_part(state: ImportState, layers: DrawnLayers, name: str, base_part: DrawnPart) -> Optional[PartGeometry]:
    """Mesh a part and match every view's drawing onto it, refining the mesh while an outline strays.

    With the default edge length a part is meshed again with edges 0.7 times
    as long (up to 5 times) while any view's boundary is farther than
    `OUTLINE_TOLERANCE` from its drawing, or (twice at most) while a view
    would flip a triangle: a finer mesh follows a tighter curve.
    """
    origin, height, poses, base_index = layers.origin, layers.height, layers.poses, layers.base_index
    others = layers.drawings_of(name)
    mixed = False
    for _p, _j, pose, view, part in others:
        if part.is_line != base_part.is_line:
            mixed = True
            drawn, base = ("a line (a stroke without a fill)", "a filled shape") if part.is_line else \
                ("a filled shape", "a line (a stroke without a fill)")
            state.problem(state.where(pose, view, part), f"drawn as {drawn} here and as {base} in the base view "
                          "(hint: draw the part the same way in every view: fill:none and a stroke for a line)",
                          part.line)
    if mixed:
        return None
    if base_part.is_line:
        g = line_geometry(state, base_part, height, others)
        g.shapes[(0, base_index)] = g.mesh.vertices
        return g
    scale, g = 1.0, None
    warned = len(state.warnings)
    for attempt in range(6):
        del state.warnings[warned:]  # each attempt matches every view again: keep only the last one's warnings
        before = len(state.problems)
        g = _base_mesh(state, base_part, origin, height, poses, base_index, scale)
        if g is None:
            return None
        for p, j, pose, view, part in others:
            match_view(state, g, part, origin, height, pose, view, (p, j))
        fixed = g.kept or state.options.edge_length is not None or attempt == 5
        if len(state.problems) > before:
            if fixed or attempt >= 2 or any(q.code != FLIPS for q in state.problems[before:]):
                return None
            del state.problems[before:]
        elif fixed or _part_distance(g) <= OUTLINE_TOLERANCE * height:
            return g
        scale *= 0.7
    return g


def _part_distance(g):
    return outline_distance({"part": g}, 1.0)


def _base_mesh(state, part, origin, height, poses, base_index, scale=1.0):
    """The part's mesh from its base view's drawing: the kept ``data-toon25d-mesh`` where it fits
    the outline (as it is, or moved onto it), else `outline_mesh` of each outline with its holes."""
    where = state.where(poses[0], poses[0].views[base_index], part)
    loops = part.model_loops
    rule = part.fill_rule
    if not simple_loops(state, where, part.line, loops, rule):
        return None
    kept = kept_mesh(state, part, origin, where)
    organized = organize_loops(loops, state.nesting(loops, rule))
    if kept is not None:
        if not state.within_vertex_limit(where, part.line, len(kept.vertices)):
            return None
        mesh = kept
        deform = arap_deform_precompute(mesh.vertices, mesh.triangles, np.concatenate(mesh.loops))
        drawn = [(pts, nodes) for pts, nodes, _ in organized]
        if same_loops(mesh, drawn, mesh.vertices, height):
            g = PartGeometry(mesh=mesh, deform=deform, kept=True)
            g.shapes[(0, base_index)] = mesh.vertices
            g.drawn[(0, base_index)] = loops
            return g
        if [len(loop) for loop in mesh.loops] == [int(n.sum()) for _, n in drawn] and \
                part_structure(state, part) == mesh_structure(mesh):
            try:
                moved = match_outline(mesh, drawn, deform)
                mesh = Mesh(moved, mesh.triangles, mesh.boundary, mesh.loops, mesh.loop_params)
                g = PartGeometry(mesh=mesh, deform=arap_deform_precompute(moved, mesh.triangles,
                                                                          np.concatenate(mesh.loops)), kept=True)
                g.shapes[(0, base_index)] = moved
                g.drawn[(0, base_index)] = loops
                return g
            except MatchError:
                pass  # remesh below
    edge = state.options.edge_length
    polygons = state.nesting(loops, rule)
    k, plan = 0, []
    for _outer, holes in polygons:
        poly = organized[k:k + 1 + len(holes)]
        k += 1 + len(holes)
        # Each loop's area about its own first point: about the origin, a tiny loop far from it
        # cancels to nothing (and the default edge to 1e-151).
        area = abs(polygon_area(poly[0][0] - poly[0][0][0])) - sum(abs(polygon_area(h[0] - h[0][0])) for h in poly[1:])
        e = edge if edge is not None else scale * min(height / 30.0, math.sqrt(max(area, 1e-300)) / 5.0,
                                                     _gradient_edge(part))
        plan.append(([p for p, _, _ in poly], e, [n for _, n, _ in poly]))
    if not state.within_vertex_limit(where, part.line, sum(estimate_mesh_vertices(*piece) for piece in plan)):
        return None
    pieces = []
    for piece_loops, e, piece_nodes in plan:
        try:
            pieces.append(outline_mesh(piece_loops, e, nodes=piece_nodes))
        except MeshingError as err:
            state.problem(where, str(err).replace("outline_mesh: ", "cannot mesh the outline: "), part.line,
                          err.code, **err.data)
            return None
    mesh = _concatenate(pieces)
    g = PartGeometry(mesh=mesh, deform=arap_deform_precompute(mesh.vertices, mesh.triangles,
                                                              np.concatenate(mesh.loops)))
    g.shapes[(0, base_index)] = mesh.vertices
    g.drawn[(0, base_index)] = loops
    return g


def _gradient_edge(part):
    """The edge length a part's radial gradient asks for (`RADIAL_EDGE` of its radius, model units), else inf.

    A gradient is drawn linearly across each triangle: a linear one is exact between its stops,
    a radial one is not.
    """
    placed = getattr(part, "gradient", None)
    if placed is None or placed.gradient.kind != "radial":
        return math.inf
    g = placed.gradient
    scale = math.sqrt(abs(np.linalg.det(np.asarray(g.transform, dtype=float)[:, :2])))
    if g.units == "objectBoundingBox":
        x0, y0, x1, y1 = (float(v) for v in placed.bbox)
        scale *= math.sqrt(abs((x1 - x0) * (y1 - y0)))
    scale *= math.sqrt(abs(np.linalg.det(np.asarray(placed.matrix, dtype=float)[:, :2])))
    radius = float(g.geometry.get("r", 0.0)) * scale
    return RADIAL_EDGE * radius if radius > 0 and math.isfinite(radius) else math.inf


def _concatenate(pieces):
    if len(pieces) == 1:
        return pieces[0]
    vertices, triangles, loops, params, offset = [], [], [], [], 0
    for m in pieces:
        vertices.append(m.vertices)
        triangles.append(m.triangles + offset)
        loops.extend(loop + offset for loop in m.loops)
        params.extend(m.loop_params)
        offset += len(m.vertices)
    return Mesh(np.vstack(vertices), np.vstack(triangles), sum(m.boundary for m in pieces), loops, params)
