"""A read drawing into a source-format document: meshes, matched views, inferred parts, depths.

Design notes
------------
* The origin of model space is the root's ``data-toon25d-origin`` (page units),
  else the centre of the base view's drawing (the box around all its parts):
  every view turns about that one page point, so views are drawn on top of one
  another, as Inkscape layers are.
* Meshes come from the base view's outlines (`outline_mesh`, holes allowed).
  A part exported by `export-svg` carries its mesh (``data-toon25d-mesh``) and
  each view its vertices (``data-toon25d-vertices``): an outline that is
  unchanged keeps them exactly; a base outline moved with the same nodes
  deforms the kept mesh (so every other view's vertices stay valid).
* Other views are matched onto the base mesh (`match_outline`).
* A part missing from a view is hidden there; its anchor is where eq. (1)'s 3D
  anchor (from the views that draw it) projects, and its shape is the nearest
  drawn view's shape, turned by the difference of the views' rolls.
"""
import graphlib
import math
from dataclasses import dataclass, field

import numpy as np

from toon25d.core import area_centroid, estimate_anchors_3d, euler_to_matrix, triangle_signed_areas

from .arap_deform import arap_deform_precompute
from .boundary_loops import MAX_LOOPS, LoopLimitError, boundary_loops, nest_loops
from .drawn_stacking import back_to_front, disagreeing_pairs, drawn_depths, stacking_margins
from .errors import DrawingProblem
from .line_art import LINE_SPACING, line_mesh, line_plan, line_vertices, resample_line, view_line_vertices
from .match_outline import MatchError, match_outline
from .outline_geometry import distance_to_loops, polygon_area
from .polygon_mesh import MAX_MESH_VERTICES, Mesh, MeshingError, estimate_mesh_vertices, outline_mesh
from .read_svg import PRESET_ANGLES, DrawnPart, DrawnView

# An outline within this fraction of the drawing's height of a kept mesh's
# boundary is "unchanged": far below a pixel, far above the 8 significant
# digits that editors such as Inkscape write coordinates with.
UNCHANGED = 1e-5
# Default meshing refines a part until its boundary is this close to the drawn
# outline (a fraction of the height): half the 0.5% a key view may differ from
# its drawing, so matched views (whose boundaries are as fine) stay inside it.
OUTLINE_TOLERANCE = 0.0025
# Another view's gradient "differs" from the base view's where its colors at the view's vertices are
# this far from the base's at the same vertices (0..1 per channel): 5 of 255, a visible step.
GRADIENT_DIFFERS = 5.0 / 255.0
# --depth order: one step of stacking is this fraction of the height.
ORDER_STEP = 0.01
# A view made by mirroring takes its parts' vertices from their partners' mirrored (see
# `_mirror_correspondence`) where the base drawing is symmetric to within this fraction of the
# height (2%: a hand-drawn front view is rarely more exact, and a part off by more is not the
# mirror image of its partner).
MIRROR_FIT = 0.02
# A part with a radial gradient is meshed with edges at most this fraction of the gradient's
# radius: drawn linearly across each triangle, a 40-unit cheek's gradient was 20 of 255 off on
# the default mesh, 5 of 255 with edges a fifth of its radius.
RADIAL_EDGE = 0.2
# --depth drawn: two overlapping parts are at least this fraction of the height apart in
# depth, in a key view, in their drawn order (half an --depth order step: enough that
# the blend of two key views that agree keeps the order, small beside a part's size).
DRAWN_GAP = 0.005
# --depth drawn: shapes overlap when they share more than this fraction of the height
# squared (2.5 px^2 on a 500 px character): touching outlines do not count.
OVERLAP_AREA = 1e-5
# Vertices of all the parts' meshes together, and those times the key views (every view holds every
# vertex: the model's size): the mesher's own limit is one mesh's. Meshing costs about 0.7 ms a
# vertex and a view's matching about 0.04 ms; the largest sample has 3,438 vertices, 27,504 in all
# its views (parade).
MAX_MODEL_VERTICES = 32_768
MAX_VIEW_VERTICES = 262_144


DEPTH_MODES = ("drawn", "anchors", "order")


@dataclass(frozen=True)
class ImportOptions:
    """How a drawing becomes a model; every field has a default.

    Attributes
    ----------
    depth : {"drawn", "anchors", "order"}
        "drawn" (the default): depth from the 3D anchors, moved as little as
        needed in each key view for overlapping parts to stack as drawn;
        "anchors" (the paper's): depth from the 3D anchors, the stacking order
        ignored; "order": each view's stacking order becomes per-view depths
        (ranks), so every key view stacks as drawn, overlapping or not.
    edge_length : float or None
        Target mesh edge length in model units (the drawing's user units). Default: per
        part, the smaller of 1/30 of the drawing's height and 1/5 of the
        square root of the part's area.
    mirror : tuple of (str, str)
        ``(source, target)`` view names: the target view is made from the
        source view mirrored left-right, parts paired by ``_l``/``_r`` and
        ``left``/``right`` suffixes.
    auto_mirror : bool
        Without `mirror`: a drawing with a ``right`` view and no ``left`` one
        (or the other way round) gets the missing one mirrored from the drawn
        one, when the parts' left/right pairing is unambiguous
        (`side_pairing`).
    """

    depth: str = "drawn"
    edge_length: float = None
    mirror: tuple = ()
    auto_mirror: bool = True

    def __post_init__(self):
        if self.depth not in DEPTH_MODES:
            raise ValueError(f"import: depth must be one of {', '.join(DEPTH_MODES)}, got {self.depth!r}")
        if self.edge_length is not None and not (math.isfinite(self.edge_length) and self.edge_length > 0):
            raise ValueError(f"import: edge length must be a positive number, got {self.edge_length}")


@dataclass(frozen=True)
class LineGeometry:
    """How a line part's strip is built (the same in every view).

    Attributes
    ----------
    plans : list of (S_i,) int arrays
        Samples per span between nodes, per subpath (`line_plan`).
    closed : list of bool
    stroke : DrawnStroke
        The base view's stroke (its join, cap and miter limit hold in every view).
    scale : list of (M_i,) arrays
        Offset factors (`line_mesh`).
    """

    plans: list
    closed: list
    stroke: object
    scale: list


@dataclass
class PartGeometry:
    """A part's mesh and where each view's drawing of it came from."""

    mesh: Mesh
    line: LineGeometry = None  # a line part (a stroke without a fill)
    deform: object = None
    kept: bool = False  # the mesh came from the drawing's data-toon25d-mesh
    shapes: dict = field(default_factory=dict)  # (pose index, view index) -> (n, 2) vertices
    drawn: dict = field(default_factory=dict)  # (pose index, view index) -> list of drawn loops (model units)


class _Converter:
    def __init__(self, drawing, options):
        self.d = drawing
        self.o = options
        self.problems = []
        self.warnings = drawing.warnings  # the drawing's own list: a failed import reports them too
        self.inferred = []
        self.origin = np.zeros(2)
        self.vertices = 0  # in the meshes of the parts done
        self.vertex_limit = MAX_MODEL_VERTICES  # lowered for many key views (`MAX_VIEW_VERTICES`)
        self.over_limit = False

    def problem(self, where, message, line=None):
        self.problems.append(DrawingProblem(self.d.source, where, message, line))


def drawing_to_document(drawing, options=None):
    """Build the source-format document of a drawing.

    Parameters
    ----------
    drawing : read_svg.Drawing
        Without problems.
    options : ImportOptions, optional

    Returns
    -------
    document : dict
        The ``*.toon.json`` document (not validated yet).
    geometry : dict
        Part name -> PartGeometry (for the import report).
    problems : list of DrawingProblem
        Empty when the document is complete.
    """
    options = ImportOptions() if options is None else options
    c = _Converter(drawing, options)
    poses = drawing.poses
    base_name = drawing.root.get("base")
    views0 = poses[0].views
    names = [v.name for v in views0]
    if base_name is not None and base_name not in names:
        c.problem("", f"data-toon25d-base names no view: {base_name!r} (views: {', '.join(names)})")
        return None, {}, c.problems
    base_index = names.index(base_name) if base_name is not None else 0
    for p, pose in enumerate(poses):
        _check_views(c, pose, p)
    if c.problems:
        return None, {}, c.problems
    base_view = views0[base_index]
    if not base_view.parts:
        c.problem(_where(poses[0], base_view, None, drawing.posed), "the base view draws no parts (hint: every part "
                  "is drawn in the base view, the first view layer unless data-toon25d-base names another)",
                  base_view.line)
        return None, {}, c.problems
    part_names = _part_order(c, [part.name for part in base_view.parts])
    for p, pose in enumerate(poses):
        for view in pose.views:
            for part in view.parts:
                if part.name not in part_names:
                    c.problem(_where(pose, view, part, drawing.posed),
                              f"part {part.name!r} is not in the base view {base_view.name!r}"
                              f"{_did_you_mean(part.name, part_names)} (hint: every part is drawn in the base view, "
                              "hidden there with display:none if it should not show)", part.line)
    if c.problems:
        return None, {}, c.problems

    origin = _origin(c, base_view)
    if origin is None:
        return None, {}, c.problems
    c.origin = origin
    height = _height(base_view, origin)
    for pose in poses:
        for view in pose.views:
            for part in view.parts:
                part.model_loops = [(_to_model(pts, origin), nodes) for pts, nodes in part.loops]
    for src, dst in options.mirror:
        _mirror_views(c, poses, src, dst)
    if options.auto_mirror and not options.mirror and (drawing.root.get("mirror") or "").strip().lower() != "none":
        _mirror_missing_side(c, poses)
    if c.problems:
        return None, {}, c.problems

    geometry = {}
    base_parts = {part.name: part for part in base_view.parts}
    c.vertex_limit = min(MAX_MODEL_VERTICES, MAX_VIEW_VERTICES // sum(len(pose.views) for pose in poses))
    for name in part_names:
        g = _part_geometry(c, name, base_parts[name], origin, height, poses, base_index)
        if c.over_limit:
            return None, geometry, c.problems  # every part after it would be over too: one line says it
        if g is not None:
            geometry[name] = g
            c.vertices += len(g.mesh.vertices)
    if c.problems:
        return None, geometry, c.problems
    _mirror_correspondence(poses, base_index, geometry, height)
    document = _document(c, poses, base_index, part_names, geometry, origin, height)
    drawing.inferred[:] = c.inferred
    return document, geometry, c.problems


# -- checks ------------------------------------------------------------------

def _part_order(c, drawn):
    """The parts' source order: the root's ``data-toon25d-parts`` (JSON list) first, then the base view's order."""
    import json

    text = c.d.root.get("parts")
    if text is None:
        return drawn
    try:
        listed = json.loads(text)
        if not isinstance(listed, list) or not all(isinstance(n, str) for n in listed):
            raise ValueError
    except (ValueError, RecursionError):  # RecursionError: nested deeper than Python's JSON decoder goes
        c.warnings.append("data-toon25d-parts is not a JSON list of names: the base view's order is used")
        return drawn
    # Sets: the list may be as long as the file; a name listed twice counts once.
    drawn_names = set(drawn)
    ordered = list(dict.fromkeys(n for n in listed if n in drawn_names))
    placed = set(ordered)
    return ordered + [n for n in drawn if n not in placed]


def _check_views(c, pose, p):
    seen = {}
    for view in pose.views:
        where = _where(pose, view, None, c.d.posed)
        if view.name in seen:
            c.problem(where, f"two views named {view.name!r} (lines {seen[view.name].line} and {view.line}); "
                             "rename one", view.line)
            continue
        seen[view.name] = view
        names = {}
        for part in view.parts:
            if part.name in names:
                c.problem(_where(pose, view, part, c.d.posed),
                          f"two parts named {part.name!r} in this view (lines {names[part.name].line} and {part.line})"
                          " (hint: rename one, or join them into one path if they are one part)", part.line)
            names[part.name] = part
    rotations = [(view, euler_to_matrix(*view.angles)) for view in pose.views]
    for a in range(len(rotations)):
        for b in range(a):
            if np.linalg.norm(rotations[a][1] - rotations[b][1]) < 1e-4:
                va, vb = rotations[a][0], rotations[b][0]
                c.problem(_where(pose, va, None, c.d.posed),
                          f"same rotation as view {vb.name!r} (yaw {va.angles[0]:g}, pitch {va.angles[1]:g}, "
                          f"roll {va.angles[2]:g}): key views must differ (hint: give one of them other angles "
                          "in its label, or delete it)", va.line)
    if not pose.views:
        c.problem(f"pose {pose.name!r}", "the pose has no views", pose.line)


def _origin(c, base_view):
    text = c.d.root.get("origin")
    if text is not None:
        try:
            x, y = (float(v) for v in text.replace(",", " ").split())
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError
            return np.array([x, -y])
        except ValueError:
            c.problem("<svg>", f"data-toon25d-origin={text!r}: expected two numbers 'X Y' in page units")
            return None
    pts = np.vstack([pts for part in base_view.parts for pts, _ in part.loops])
    return 0.5 * (pts.min(axis=0) + pts.max(axis=0))


def _height(base_view, origin):
    ys = np.concatenate([pts[:, 1] for part in base_view.parts for pts, _ in part.loops])
    return float(ys.max() - ys.min()) or 1.0


def _to_model(points, origin):
    return np.asarray(points, dtype=float) - origin


# -- meshes ------------------------------------------------------------------

def _part_geometry(c, name, base_part, origin, height, poses, base_index):
    """Mesh a part and match every view's drawing onto it, refining the mesh while an outline strays.

    With the default edge length a part is meshed again with edges 0.7 times
    as long (up to 5 times) while any view's boundary is farther than
    `OUTLINE_TOLERANCE` from its drawing, or (twice at most) while a view
    would flip a triangle: a finer mesh follows a tighter curve.
    """
    others = [(p, j, pose, view, part) for p, pose in enumerate(poses) for j, view in enumerate(pose.views)
              for part in view.parts if part.name == name and not (p == 0 and j == base_index)]
    mixed = False
    for p, j, pose, view, part in others:
        if part.is_line != base_part.is_line:
            mixed = True
            drawn, base = ("a line (a stroke without a fill)", "a filled shape") if part.is_line else \
                ("a filled shape", "a line (a stroke without a fill)")
            c.problem(_where(pose, view, part, c.d.posed), f"drawn as {drawn} here and as {base} in the base view "
                      "(hint: draw the part the same way in every view: fill:none and a stroke for a line)",
                      part.line)
    if mixed:
        return None
    if base_part.is_line:
        g = _line_geometry(c, base_part, height, others)
        g.shapes[(0, base_index)] = g.mesh.vertices
        return g
    scale, g = 1.0, None
    warned = len(c.warnings)
    for attempt in range(6):
        del c.warnings[warned:]  # each attempt matches every view again: keep only the last one's warnings
        before = len(c.problems)
        g = _base_mesh(c, base_part, origin, height, poses, base_index, scale)
        if g is None:
            return None
        for p, j, pose, view, part in others:
            _match_view(c, g, part, origin, height, pose, view, (p, j))
        fixed = g.kept or c.o.edge_length is not None or attempt == 5
        if len(c.problems) > before:
            if fixed or attempt >= 2 or any("flipping" not in q.message for q in c.problems[before:]):
                return None
            del c.problems[before:]
        elif fixed or _part_distance(g) <= OUTLINE_TOLERANCE * height:
            return g
        scale *= 0.7
    return g


def _line_geometry(c, base_part, height, others):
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
        where = _where(pose, view, part, c.d.posed)
        if list(part.closed) != list(base_part.closed):
            c.problem(where, f"{_describe_lines(part.closed)} here, {_describe_lines(base_part.closed)} in the base "
                             "view (hint: draw the same subpaths, open or closed alike, in every view)", part.line)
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


def _part_distance(g):
    return outline_distance({"part": g}, 1.0)


def _organize(loops, rule="evenodd"):
    """Loops nested into outlines and holes, flattened in that order, oriented (outline ccw, holes cw)."""
    polygons = nest_loops([pts for pts, _ in loops], rule)
    out = []
    for outer, holes in polygons:
        for k, idx in enumerate([outer] + holes):
            pts, nodes = loops[idx]
            if (polygon_area(pts) > 0) != (k == 0):
                pts = np.vstack([pts[:1], pts[:0:-1]])
                nodes = np.concatenate([nodes[:1], nodes[:0:-1]])
            out.append((pts, nodes, k == 0))
    return polygons, out


def _structure(loops, rule="evenodd"):
    polygons = nest_loops([pts for pts, _ in loops], rule)
    return [len(h) for _, h in polygons]


def _simple(c, where, line, loops, rule="evenodd"):
    """Located problems for loops that cross themselves or each other."""
    import shapely
    from shapely.geometry import LinearRing, Polygon

    ok = True
    for pts, _ in loops:
        ring = LinearRing(pts)
        if not ring.is_simple:
            reason = shapely.is_valid_reason(Polygon(pts))
            at = ""
            m = reason.split("[")
            if len(m) > 1:
                try:
                    x, y = (float(v) for v in m[1].rstrip("]").split()[:2])
                    # Back to the drawing's own coordinates (user units, y down), as an editor shows them.
                    at = f" near x={x + c.origin[0]:.1f}, y={-(y + c.origin[1]):.1f}"
                except ValueError:
                    pass
            c.problem(where, f"the outline crosses itself{at} (hint: Inkscape's Path > Union untangles it, "
                             "or move the nodes so the outline does not cross)", line)
            ok = False
    if ok and len(loops) > 1:
        polygons = nest_loops([pts for pts, _ in loops], rule)
        for outer, holes in polygons:
            poly = Polygon(loops[outer][0], [loops[h][0] for h in holes])
            shell = Polygon(loops[outer][0])
            if any(Polygon(loops[h][0]).equals(shell) for h in holes):
                # A subpath drawn again over its outline cancels it (even-odd, or windings +1 and -1).
                c.problem(where, "the shape fills nothing: a subpath is drawn again exactly over its outline "
                                 "(hint: delete the copy, e.g. with Path > Break Apart, then delete one of the two)",
                          line)
                ok = False
            elif not poly.is_valid:
                c.problem(where, f"the outline's subpaths cross or touch each other ({shapely.is_valid_reason(poly)})"
                                 " (hint: a hole must lie inside its outline without touching it)", line)
                ok = False
    return ok


def _base_mesh(c, part, origin, height, poses, base_index, scale=1.0):
    where = _where(poses[0], poses[0].views[base_index], part, c.d.posed)
    loops = part.model_loops
    rule = part.fill_rule
    if not _simple(c, where, part.line, loops, rule):
        return None
    kept = _kept_mesh(c, part, origin, where)
    _, organized = _organize(loops, rule)
    if kept is not None:
        if not _within_vertex_limit(c, where, part.line, len(kept.vertices)):
            return None
        mesh = kept
        deform = arap_deform_precompute(mesh.vertices, mesh.triangles, np.concatenate(mesh.loops))
        drawn = [(pts, nodes) for pts, nodes, _ in organized]
        if _same_loops(mesh, drawn, mesh.vertices, height):
            g = PartGeometry(mesh=mesh, deform=deform, kept=True)
            g.shapes[(0, base_index)] = mesh.vertices
            g.drawn[(0, base_index)] = loops
            return g
        if [len(l) for l in mesh.loops] == [int(n.sum()) for _, n in drawn] and _structure(loops, rule) == \
                _structure([(mesh.vertices[l], None) for l in mesh.loops]):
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
    edge = c.o.edge_length
    polygons, _ = _organize(loops, rule)
    k, plan = 0, []
    for outer, holes in polygons:
        poly = organized[k:k + 1 + len(holes)]
        k += 1 + len(holes)
        # Each loop's area about its own first point: about the origin, a tiny loop far from it
        # cancels to nothing (and the default edge to 1e-151).
        area = abs(polygon_area(poly[0][0] - poly[0][0][0])) - sum(abs(polygon_area(h[0] - h[0][0])) for h in poly[1:])
        e = edge if edge is not None else scale * min(height / 30.0, math.sqrt(max(area, 1e-300)) / 5.0,
                                                     _gradient_edge(part))
        plan.append(([p for p, _, _ in poly], e, [n for _, n, _ in poly]))
    if not _within_vertex_limit(c, where, part.line, sum(estimate_mesh_vertices(*piece) for piece in plan)):
        return None
    pieces = []
    for piece_loops, e, piece_nodes in plan:
        try:
            pieces.append(outline_mesh(piece_loops, e, nodes=piece_nodes))
        except MeshingError as err:
            c.problem(where, str(err).replace("outline_mesh: ", "cannot mesh the outline: "), part.line)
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


def _within_vertex_limit(c, where, line, count):
    """Whether a part's mesh of about `count` vertices keeps the model within `c.vertex_limit`
    (an estimate past counting is left to the mesher, which names an edge length that fits)."""
    total = c.vertices + count
    if total <= c.vertex_limit or not math.isfinite(total):
        return True
    views = "" if c.vertex_limit == MAX_MODEL_VERTICES else \
        f" ({MAX_VIEW_VERTICES:,} vertices in all its key views together)"
    c.problem(where, f"the model's meshes would have about {total:,.0f} vertices with this part's, over the limit "
                     f"of {c.vertex_limit:,}{views} (hint: a longer edge length with --edge, or fewer parts or views)",
              line)
    c.over_limit = True
    return False


def _concatenate(pieces):
    if len(pieces) == 1:
        return pieces[0]
    vertices, triangles, loops, params, offset = [], [], [], [], 0
    for m in pieces:
        vertices.append(m.vertices)
        triangles.append(m.triangles + offset)
        loops.extend(l + offset for l in m.loops)
        params.extend(m.loop_params)
        offset += len(m.vertices)
    return Mesh(np.vstack(vertices), np.vstack(triangles), sum(m.boundary for m in pieces), loops, params)


def _kept_mesh(c, part, origin, where):
    """The mesh an `export-svg` kept in ``data-toon25d-mesh``, in model units, or None.

    A kept mesh that does not parse, or is over the mesher's limits
    (`polygon_mesh.MAX_MESH_VERTICES`, `boundary_loops.MAX_LOOPS`), is a
    warning: the part is meshed anew from its outline, which those limits bound.
    """
    text = part.data.get("mesh")
    if text is None:
        return None
    try:
        vtext, ttext = text.split(";")
        # One ',' a vertex as export-svg writes them: a text of far more is refused before it is parsed.
        if vtext.count(",") > MAX_MESH_VERTICES:
            raise _KeptMeshTooLarge
        vertices = _parse_points(vtext, part.data["matrix"]) - origin
        if len(vertices) > MAX_MESH_VERTICES:
            raise _KeptMeshTooLarge
        triangles = np.array([[int(i) for i in t.split(",")] for t in ttext.split()], dtype=np.int64)
        if triangles.ndim != 2 or triangles.shape[1] != 3 or triangles.min() < 0 or triangles.max() >= len(vertices):
            raise ValueError
        if len(np.unique(triangles)) != len(vertices):
            raise ValueError
    except _KeptMeshTooLarge:
        c.warnings.append(f"{where}: data-toon25d-mesh has over {MAX_MESH_VERTICES:,} vertices, the mesher's limit; "
                          "the part is meshed anew")
        return None
    except (ValueError, KeyError, IndexError, OverflowError):  # OverflowError: an index too large for int64
        c.warnings.append(f"{where}: data-toon25d-mesh does not parse; the part is meshed anew")
        return None
    if np.any(triangle_signed_areas(vertices, triangles) <= 0):
        return None
    loops = boundary_loops(triangles)
    # Order the loops as the outline's subpaths are ordered (outlines, each followed by its holes).
    try:
        polygons = nest_loops([vertices[l] for l in loops])
    except LoopLimitError:
        c.warnings.append(f"{where}: data-toon25d-mesh has over {MAX_LOOPS:,} boundary loops, the limit; the part "
                          "is meshed anew")
        return None
    ordered = [loops[i] for outer, holes in polygons for i in [outer] + holes]
    params = [np.arange(len(l), dtype=float) for l in ordered]
    return Mesh(vertices, triangles, sum(len(l) for l in ordered), ordered, params)


class _KeptMeshTooLarge(ValueError):
    """A ``data-toon25d-mesh`` over `MAX_MESH_VERTICES`."""


def _parse_points(text, matrix):
    values = np.array([float(v) for v in text.replace(",", " ").split()], dtype=float)
    if len(values) % 2 or not np.all(np.isfinite(values)):
        raise ValueError
    pts = values.reshape(-1, 2)
    return pts @ matrix[:, :2].T + matrix[:, 2]


def _same_loops(mesh, drawn, vertices, height):
    """Whether drawn loops are exactly the polygons through a shape's boundary loops (node for node)."""
    if len(drawn) != len(mesh.loops):
        return False
    for idx, (pts, nodes) in zip(mesh.loops, drawn):
        corners = pts[nodes]
        if len(corners) != len(idx):
            return False
        if np.abs(corners - vertices[idx]).max() > UNCHANGED * height:
            return False
        # Straight between nodes: the dense points are all nodes.
        if len(pts) != len(corners):
            return False
    return True


# -- other views ---------------------------------------------------------------

def _match_view(c, g, part, origin, height, pose, view, key):
    where = _where(pose, view, part, c.d.posed)
    loops = part.model_loops
    rule = part.fill_rule
    if not _simple(c, where, part.line, loops, rule):
        return
    _, organized = _organize(loops, rule)
    drawn = [(pts, nodes) for pts, nodes, _ in organized]
    g.drawn[key] = loops
    kept = part.data.get("vertices")
    if kept is not None:
        try:
            vertices = _parse_points(kept, part.data["matrix"]) - origin
            same_size = len(vertices) == len(g.mesh.vertices)
            # A kept shape turned over runs its boundary the other way round.
            as_kept = _reversed_loops(drawn) if same_size and _all_clockwise(vertices, g.mesh.triangles) else drawn
            if same_size and _same_loops(g.mesh, as_kept, vertices, height):
                g.shapes[key] = vertices
                return
        except (ValueError, KeyError):
            pass
    base_structure = _structure([(g.mesh.vertices[l], None) for l in g.mesh.loops])
    if _structure(loops, rule) != base_structure:
        c.problem(where, f"the outline has {_describe_structure(_structure(loops, rule))} here but "
                         f"{_describe_structure(base_structure)} in the base view (hint: draw the same outlines and "
                         "holes in every view)", part.line)
        return
    from .match_outline import loop_node_count, mirror_loops, start_node_offset

    # Drawn mirrored (Flip Horizontal): matched onto the mirrored mesh, every triangle turned over alike.
    # A --mirror view's part (its source partner mirrored) is read the same way: the mirror image of a
    # turned-over foot is a turned-over foot; its nodes run backwards, so it is matched by arc length.
    turned = _reads_mirrored(c, g, pose, part, drawn)
    by_arc_length = part.mirrored
    if turned and _faces_away(c, view) and not _turned_in_profile(c, g, pose, view, part.name):
        # Seen from behind every outline is the mirror image of the front's: a volume, not a part turning
        # over. Matched as drawn, by arc length (its mirrored nodes run backwards), with no start warning.
        # A part already turned over in a view that does not face away (a foot flipped in profile) stays
        # turned over behind, else it would spin half a turn between that view and this one.
        turned, by_arc_length = False, True
    forced = _forced_reading(c, where, part)
    if forced is not None:
        turned, by_arc_length = forced, part.mirrored
    if not part.mirrored and not by_arc_length:
        # The start is checked in the reading's own frame: a mirrored outline against the mirrored base.
        for k, ((pts, nodes), idx, params) in enumerate(zip(mirror_loops(drawn) if turned else drawn, g.mesh.loops,
                                                            g.mesh.loop_params)):
            if int(nodes.sum()) == loop_node_count(params):
                off = start_node_offset(g.mesh.vertices[idx], params, pts, nodes)
                if off:
                    mirrored = (" (the outline is drawn mirrored, so counted from the node that mirrors the base "
                                "view's first one)" if turned else "")
                    c.warnings.append(f"{where} (line {part.line}): the outline seems to start {off} node"
                                      f"{'s' if off != 1 else ''} along from where the base view's starts{mirrored}, "
                                      "so the part will spin between the views (hint: start the path at the matching "
                                      "node)")
                    break
    try:
        # A --mirror outline's nodes run backwards: match it by arc length, not node to node.
        g.shapes[key] = match_outline(g.mesh, drawn, g.deform, by_arc_length=by_arc_length, mirrored=turned)
        return
    except MatchError as e:
        failed = e
    if not part.mirrored and forced is None:
        # The other reading, where only it lays the mesh down without a flip (a foot turned the other
        # way that the shape alone did not tell): taken, and said.
        try:
            g.shapes[key] = match_outline(g.mesh, drawn, g.deform, mirrored=not turned)
            c.warnings.append(f"{where} (line {part.line}): the outline could only be laid onto the part's mesh "
                              + ("as drawn, not mirrored" if turned else "mirrored: the part turns over (through "
                                 "edge-on) between this view and the base view")
                              + " (hint: if it should not, draw it as the base view's outline is drawn)")
            return
        except MatchError:
            pass
    c.problem(where, _flip_message(c, g, part, drawn, failed, turned), part.line)


# Flipped triangles a match error names the drawn nodes near (the nearest first).
FLIP_NODES_SHOWN = 4


def _flip_message(c, g, part, drawn, error, turned):
    """Why a view's outline cannot be laid onto the mesh: the drawn nodes near the flipped triangles,
    in the drawing's own coordinates (page units, y down, as Inkscape shows them), and what to change."""
    tri = g.mesh.triangles[error.flipped]
    centers = error.vertices[tri].mean(axis=1)  # (k, 2) model units, where the best attempt put them
    nodes = np.vstack([pts[marks] for pts, marks in drawn])
    distance = np.linalg.norm(centers[:, None, :] - nodes[None, :, :], axis=2)  # (k, nodes)
    if part.mirrored:
        nodes = nodes * [-1.0, 1.0]  # a --mirror view's outline: named where it is drawn, in its source view
    nearest = np.unique(distance.argmin(axis=1))
    # The nodes nearest to most flipped triangles first: where the outline bends too hard.
    votes = np.bincount(distance.argmin(axis=1), minlength=len(nodes))[nearest]
    shown = nearest[np.argsort(-votes, kind="stable")][:FLIP_NODES_SHOWN]
    # Back to the drawing's own coordinates (page units, y down), as Inkscape's node toolbar shows them.
    at = ", ".join(f"({nodes[k, 0] + c.origin[0]:.1f}, {-(nodes[k, 1] + c.origin[1]):.1f})" for k in shown)
    more = f" and {len(nearest) - len(shown)} more" if len(nearest) > len(shown) else ""
    node_word = "node" if len(nearest) == 1 else "nodes"
    reading = " (read as drawn mirrored: the base view's outline turned over)" if turned else ""
    return (f"the outline cannot be laid onto the part's mesh{reading} without flipping {len(error.flipped)} of "
            f"{len(g.mesh.triangles)} triangles, near the {node_word} at x, y = {at}{more} (hint: move those nodes "
            "so the outline bends less there, or draw it with the base view's nodes: as many, the same one first)")


def _forced_reading(c, where, part):
    """The element's ``data-toon25d-mirrored`` ("true": turned over, "false": as drawn), or None."""
    text = part.data.get("mirrored")
    if text is None:
        return None
    word = text.strip().lower()
    if word in ("true", "yes", "1"):
        return True
    if word in ("false", "no", "0"):
        return False
    c.problem(where, f"data-toon25d-mirrored={text!r}: expected true or false", part.line)
    return None


def _reads_mirrored(c, g, pose, part, drawn):
    """Whether a view's drawn loops read as the base mesh mirrored (`mirror_evidence`), before the
    facing-away and ``data-toon25d-mirrored`` rules.

    A --mirror view's part reads turned over where its source element does in the source view (against
    the source part's base drawing) and the two parts' base drawings are each other's mirror images: the
    mirror of a foot turned over in the right view is the other foot turned over in the left one. A part
    mirrored onto itself (no side) comes back as drawn (turned over twice). Its own nodes cannot tell
    (mirroring runs them backwards: a mirrored ellipse starts on its other side).
    """
    from .match_outline import mirror_evidence

    if not part.mirrored:
        return bool(mirror_evidence(g.mesh, drawn, _flipped_against_base(c, part)).mirrored)
    source_view = next((v for v in pose.views if v.mirror_of is None and any(q.element is part.element
                                                                             for q in v.parts)), None)
    source = None if source_view is None else next(q for q in source_view.parts if q.element is part.element)
    base_name = c.d.root.get("base")
    base = next((v for v in c.d.poses[0].views if v.name == base_name), c.d.poses[0].views[0])
    source_base = None if source is None else next((q for q in base.parts if q.name == source.name), None)
    if source_base is None or source_base.model_loops is None or source.model_loops is None \
            or source.name == part.name:
        return False
    rule = source.fill_rule
    if _structure(source.model_loops, rule) != _structure(source_base.model_loops, source_base.fill_rule):
        return False
    as_mesh = _loops_as_mesh([(pts, nodes) for pts, nodes, _ in _organize(source_base.model_loops,
                                                                          source_base.fill_rule)[1]])
    source_drawn = [(pts, nodes) for pts, nodes, _ in _organize(source.model_loops, rule)[1]]
    if not mirror_evidence(as_mesh, source_drawn, _flipped_against_base(c, source)).mirrored:
        return False
    # The partners' base drawings, mirror images of each other (a symmetric character)?
    if _structure(source_base.model_loops, source_base.fill_rule) != \
            _structure([(g.mesh.vertices[l], None) for l in g.mesh.loops]):
        return False
    partner_drawn = [(pts, nodes) for pts, nodes, _ in _organize(source_base.model_loops, source_base.fill_rule)[1]]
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


def _turned_in_profile(c, g, pose, view, name):
    """Whether part `name` reads turned over in some other view of the pose that neither is the base view
    nor faces away (a profile, the top): its outline's own reading, or its ``data-toon25d-mirrored``."""
    base_name = c.d.root.get("base")
    base = next((v for v in c.d.poses[0].views if v.name == base_name), c.d.poses[0].views[0])
    base_structure = _structure([(g.mesh.vertices[l], None) for l in g.mesh.loops])
    for other in pose.views:
        if other is view or other.name == base.name or _faces_away(c, other):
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
            if _structure(part.model_loops, part.fill_rule) != base_structure:
                continue  # refused in its own view
            _, organized = _organize(part.model_loops, part.fill_rule)
            if _reads_mirrored(c, g, pose, part, [(pts, nodes) for pts, nodes, _ in organized]):
                return True
    return False


def _faces_away(c, view):
    """Whether a view sees the base view's picture plane from behind (its x axis on screen reversed)."""
    base_name = c.d.root.get("base")
    views = c.d.poses[0].views
    base = next((v for v in views if v.name == base_name), views[0])
    relative = euler_to_matrix(*view.angles) @ euler_to_matrix(*base.angles).T
    # The base plane's x and y axes as the view sees them: a negative determinant is the plane's back.
    return bool(np.linalg.det(relative[:2, :2]) < -1e-9)


def _flipped_against_base(c, part):
    """Whether the element's transform flips it where the base view's drawing of the part does not
    (a --mirror view's part: its source element's transform, then the view's mirror)."""
    base_name = c.d.root.get("base")
    views = c.d.poses[0].views
    base = next((v for v in views if v.name == base_name), views[0])
    base_part = next((q for q in base.parts if q.name == part.name), None)
    if base_part is None or "matrix" not in part.data or "matrix" not in base_part.data:
        return False
    mirror = -1.0 if part.mirrored else 1.0
    return bool(mirror * np.linalg.det(part.data["matrix"][:, :2]) * np.linalg.det(base_part.data["matrix"][:, :2])
                < 0)


def _all_clockwise(vertices, triangles):
    """Whether a shape is the mesh turned over (every triangle clockwise)."""
    return len(triangles) > 0 and bool(np.all(triangle_signed_areas(vertices, triangles) < 0))


def _turned_over(g, key):
    """Whether a part's shape in a view is its mesh turned over: written ``"mirrored": true`` in the document."""
    return _all_clockwise(g.shapes[key], g.mesh.triangles)


def _reversed_loops(drawn):
    """Drawn loops run the other way round, each from the same first point."""
    return [(np.vstack([pts[:1], pts[:0:-1]]), np.concatenate([nodes[:1], nodes[:0:-1]])) for pts, nodes in drawn]


def _describe_structure(structure):
    outlines = len(structure)
    holes = sum(structure)
    text = f"{outlines} outline{'s' if outlines != 1 else ''}"
    return text + (f" with {holes} hole{'s' if holes != 1 else ''}" if holes else "")


# -- mirroring -------------------------------------------------------------------

_SIDES = (("_l", "_r"), ("_L", "_R"), (".l", ".r"), (".L", ".R"), ("-l", "-r"), ("left", "right"),
          ("Left", "Right"), ("LEFT", "RIGHT"))


def mirror_partner(name, names):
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


def side_pairing(names):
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


def _mirror_missing_side(c, poses):
    """A drawing with a ``right`` view and no ``left`` (or the other way round): the missing side, mirrored."""
    names = [v.name for v in poses[0].views]
    missing = [(src, dst) for src, dst in (("right", "left"), ("left", "right")) if src in names and dst not in names]
    if not missing:
        return
    src, dst = missing[0]
    if any(not any(v.name == src for v in pose.views) or any(v.name == dst for v in pose.views) for pose in poses):
        return  # the poses differ in their views: only --mirror can say what is meant
    part_names = list(dict.fromkeys(part.name for pose in poses for view in pose.views for part in view.parts))
    pairs, unpaired = side_pairing(part_names)
    if pairs is None:
        c.warnings.append(f"note: view {dst!r} is not drawn and is not made from {src!r}: "
                          f"{', '.join(repr(n) for n in unpaired[:4])} {'has' if len(unpaired) == 1 else 'have'} "
                          f"no other-side partner (hint: draw a {dst!r} layer, or --mirror {src}:{dst} to mirror "
                          "anyway)")
        return
    _mirror_views(c, poses, src, dst)
    shown = ", ".join(f"{a}/{b}" for a, b in pairs[:4]) + (f" and {len(pairs) - 4} more" if len(pairs) > 4 else "")
    c.warnings.append(f"note: view {dst!r} is not drawn: made from {src!r}, mirrored"
                      + (f", sides swapped ({shown})" if pairs else " (no left/right parts to swap)")
                      + f" (hint: draw a {dst!r} layer to draw it yourself, or --mirror none)")


def _mirror_correspondence(poses, base_index, geometry, height):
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


def _mirror_views(c, poses, src, dst):
    """Add view `dst` to every pose: view `src` mirrored left-right about the origin, sides swapped."""
    flip = np.array([[-1.0, 0.0], [0.0, 1.0]])
    for pose in poses:
        names = [v.name for v in pose.views]
        where = f"--mirror {src}:{dst}" + (f" (pose {pose.name!r})" if c.d.posed else "")
        if src not in names:
            c.problem(where, f"no view named {src!r} to mirror (views: {', '.join(names)})")
            continue
        if dst in names:
            c.problem(where, f"view {dst!r} is drawn already (hint: delete its layer, or leave out --mirror)")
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
        pose.views.append(view)


# -- the document -------------------------------------------------------------------

def _document(c, poses, base_index, part_names, geometry, origin, height):
    base_view = poses[0].views[base_index]
    base_parts = {part.name: part for part in base_view.parts}
    parts = []
    for name in part_names:
        bp = base_parts[name]
        g = geometry[name]
        entry = {"name": name, "color": _color(bp.color)}
        bias = bp.data.get("depth-bias")
        if bias is not None:
            value = _number(c, bias, _where(poses[0], base_view, bp, c.d.posed), "data-toon25d-depth-bias", bp.line)
            if value is not None and value != 0:
                entry["depth_bias"] = value
        entry["mesh"] = {"vertices": g.mesh.vertices.tolist(), "triangles": g.mesh.triangles.tolist()}
        vertex_colors = _gradient_colors(c, poses, base_index, bp, g, origin)
        if vertex_colors is not None:
            entry["mesh"]["colors"] = vertex_colors
        if g.line is not None:
            entry["line"] = _line_entry(g.line.stroke, closed=g.line.closed,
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
                    entries[name] = _entry(c, pose, view, drawn[name], geometry[name].shapes[(p, j)],
                                           base_parts[name], p == 0 and j == base_index, origin)
                    if _turned_over(geometry[name], (p, j)):
                        entries[name]["mirrored"] = True  # drawn flipped: the part turns over (item 5)
                else:
                    entries[name] = None  # inferred below
                if c.o.depth == "order" and name in drawn:
                    entries[name]["depth"] = ranks[name] * ORDER_STEP * height
            rot = ({"preset": view.preset} if view.preset is not None
                   else {"yaw": view.angles[0], "pitch": view.angles[1], "roll": view.angles[2]})
            views.append({"name": view.name, "rotation": rot, "parts": entries})
        _infer_missing(c, pose, views, part_names, geometry, p, base_parts)
        if c.o.depth == "drawn":
            _stack_as_drawn(c, pose, p, views, part_names, geometry, base_parts, height)
        out_poses.append({"name": pose.name, "time": pose.time, "views": views})
    _add_outlines(c, poses, out_poses, parts, base_index, geometry, origin)
    doc = {"format": "toon25d/model", "version": 1, "name": _model_name(c)}
    if c.d.root.get("base") is not None:
        doc["base_view"] = c.d.root["base"]
    if c.d.root.get("alpha") is not None:
        alpha = _number(c, c.d.root["alpha"], "<svg>", "data-toon25d-alpha")
        if alpha is not None:
            doc["alpha"] = alpha
    doc["parts"] = parts
    if c.d.posed:
        doc["poses"] = out_poses
        if c.d.root.get("loop") is not None:
            doc["loop"] = c.d.root["loop"].strip().lower() in ("true", "1", "yes")
        if c.d.root.get("duration") is not None:
            duration = _number(c, c.d.root["duration"], "<svg>", "data-toon25d-duration")
            if duration is not None:
                doc["duration"] = duration
    else:
        doc["views"] = out_poses[0]["views"]
    return doc


def _line_entry(stroke, of=None, closed=None, samples=None):
    """A part's ``line`` record: what `export-svg` needs to write the stroke back."""
    entry = {"of": of} if of is not None else {}
    entry.update({"width": stroke.width, "join": stroke.join, "cap": stroke.cap, "miter_limit": stroke.miter_limit})
    if closed is not None:
        entry["closed"] = [bool(k) for k in closed]
        entry["samples"] = [int(k) for k in samples]
    return entry


def outline_name(name):
    """The name of the outline part of a stroked part `name` (an underscore, not a space: three.js's glTF
    loader turns spaces in node names into underscores, so this is the name every engine shows)."""
    return f"{name}_outline"


def _add_outlines(c, poses, out_poses, parts, base_index, geometry, origin):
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
            c.problem(_where(poses[0], base_view, bp, c.d.posed), f"its outline would be named {new!r}, the name of "
                      "another part (hint: rename that part)", bp.line)
            continue
        g = geometry[name]
        loops = list(g.mesh.loops)
        stroke = bp.stroke
        vertices, triangles, scale = line_mesh([g.mesh.vertices[l] for l in loops], True, stroke.width, stroke.join,
                                               "butt", stroke.miter_limit)
        mesh = Mesh(vertices, triangles, len(vertices), [np.arange(len(vertices))], [np.zeros(len(vertices))])
        og = PartGeometry(mesh, line=LineGeometry(None, [True] * len(loops), stroke, scale))
        entry = {"name": new, "color": _color(stroke.color)}
        if "depth_bias" in parts[k - 1]:
            entry["depth_bias"] = parts[k - 1]["depth_bias"]
        entry["mesh"] = {"vertices": vertices.tolist(), "triangles": triangles.tolist()}
        entry["line"] = _line_entry(stroke, of=name)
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
                og.shapes[(p, j)] = view_line_vertices([shape[l] for l in loops], True, width, triangles,
                                                       stroke.join, "butt", stroke.miter_limit, scale, side)
                e = {}
                if not (p == 0 and j == base_index):
                    e["vertices"] = og.shapes[(p, j)].tolist()
                color = _color(view_stroke.color) if view_stroke is not None else entry["color"]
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


def _model_name(c):
    import os

    name = c.d.root.get("name")
    if name:
        return name
    base = os.path.basename(c.d.source)
    return base[:-4] if base.lower().endswith(".svg") else (base or "drawing")


def _entry(c, pose, view, part, shape, base_part, is_base, origin):
    where = _where(pose, view, part, c.d.posed)
    entry = {}
    if not is_base:
        entry["vertices"] = shape.tolist()
    color = _color(_view_color(part, base_part, shape, origin))
    if color != _color(base_part.color):
        entry["color"] = color
    if part.hidden:
        entry["hidden"] = True
    anchor = part.data.get("anchor")
    if anchor is not None:
        try:
            point = _parse_points(anchor, part.data["matrix"])[0] - origin
            entry["anchor"] = (point * [-1.0, 1.0] if part.mirrored else point).tolist()
        except (ValueError, IndexError):
            c.problem(where, f"data-toon25d-anchor={anchor!r}: expected two numbers 'X Y'", part.line)
    depth = part.data.get("depth")
    if depth is not None and c.o.depth != "order":
        value = _number(c, depth, where, "data-toon25d-depth", part.line)
        if value is not None:
            entry["depth"] = value
    return entry


def _gradient_colors(c, poses, base_index, base_part, g, origin):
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
        where = _where(poses[0], poses[0].views[base_index], base_part, c.d.posed)
        kind = "a gradient" if base_colors is not None else "a flat color"
        c.warnings.append(f"{where}: the base view fills it with {kind}, which every view plays; these views fill "
                          f"it otherwise: {', '.join(others[:8])}{' and more' if len(others) > 8 else ''} (hint: "
                          "give the part the same fill in every view)")
    if base_colors is None:
        return None
    return [_hex_color(rgba) for rgba in base_colors]


def _view_color(part, base_part, shape, origin):
    """A drawn part's color in its view: white with its alpha where the base view's gradient colors the
    mesh; a gradient's mean color at the view's vertices where the base view is flat."""
    if base_part.gradient is not None:
        return np.array([1.0, 1.0, 1.0, part.color[3]])
    if part.gradient is not None and not part.is_line:
        mean = part.gradient.colors(np.asarray(shape) + origin).mean(axis=0)
        return mean * [1.0, 1.0, 1.0, part.color[3]]
    return part.color


def _hex_color(rgba):
    """``#rrggbb``, or ``#rrggbbaa`` where alpha is under 1 (8 bits a channel, as SVG's colors)."""
    q = [int(round(min(1.0, max(0.0, float(v))) * 255)) for v in rgba]
    return "#" + "".join(f"{v:02x}" for v in (q if q[3] < 255 else q[:3]))


def _infer_missing(c, pose, views, part_names, geometry, p, base_parts):
    rotations = [euler_to_matrix(*v.angles) for v in pose.views]
    ys = np.concatenate([pts[:, 1] for part in base_parts.values() for pts, _ in part.model_loops])
    height = float(ys.max() - ys.min()) or 1.0
    for i, name in enumerate(part_names):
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
            left_out = InferredPart(pose.views[j].name, name, pose.name if c.d.posed else None,
                                    pose.views[near].name, nearer > FACING_DEPTH, pose.views[j].mirror_of)
            c.inferred.append(left_out)
            if left_out.likely_forgotten:
                c.warnings.append(f"{left_out.where()} leaves out part {name!r}, though its place (from the views "
                                  f"that draw it) is {100 * nearer:.0f}% of the height in front of the turning "
                                  f"point, on the side that faces this view: hidden there, shaped as in view "
                                  f"{left_out.shape_view!r} (hint: draw it in layer {left_out.view!r}, or draw it "
                                  "there with display:none if it is covered on purpose)")


# A part left out of a view whose inferred anchor is this fraction of the height or more in front of the
# turning point (toward that view's camera) is on the side the view shows: likely forgotten, not covered.
FACING_DEPTH = 0.05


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
    def likely_forgotten(self):
        """Left out on the side the view faces, of a drawn view (a mirrored one follows its source's warning)."""
        return self.facing and self.mirror_of is None

    @property
    def view(self):
        return self[0]

    @property
    def part(self):
        return self[1]

    def where(self):
        """``view 'back'``, ``pose 'walk' > view 'back'`` in a posed drawing, ``view 'left' (mirrored from
        'right')`` for a view made by mirroring."""
        mirrored = f" (mirrored from {self.mirror_of!r})" if self.mirror_of is not None else ""
        return (f"pose {self.pose!r} > " if self.pose is not None else "") + f"view {self.view!r}{mirrored}"


def _stack_as_drawn(c, pose, p, views, part_names, geometry, base_parts, height):
    """``--depth drawn``: every part's depth in every view, the anchors' moved to keep the drawn stacking.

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
        posed = f"pose {pose.name!r}: " if c.d.posed else ""
        c.warnings.append(f"note: {posed}stacked as drawn where the 3D anchors would stack the other way round: "
                          f"{shown} (--depth anchors stacks by the anchors alone)")


def _bias_of(part):
    try:
        value = float(part.data.get("depth-bias", 0.0))
    except ValueError:
        return 0.0
    return value if math.isfinite(value) else 0.0


def _footprint(g, key):
    """The part's shape in one view as a shapely geometry (its outline loops, or its strip's triangles)."""
    import shapely

    shape = g.shapes.get(key)
    if shape is None:
        return None
    if g.line is not None or not g.mesh.loops:
        tris = shapely.polygons(shape[g.mesh.triangles])
        return shapely.union_all(tris[shapely.area(tris) > 0])
    solid = [shapely.Polygon(shape[l]) for l in g.mesh.loops if polygon_area(shape[l]) > 0]
    holes = [shapely.Polygon(shape[l]) for l in g.mesh.loops if polygon_area(shape[l]) < 0]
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


def _color(rgba):
    rgb = "".join(f"{int(round(float(v) * 255)):02x}" for v in rgba[:3])
    a = float(rgba[3])
    return f"#{rgb}" if a >= 1.0 else [float(int(round(float(v) * 255)) / 255) for v in rgba[:3]] + [a]


def _number(c, text, where, attribute, line=None):
    """A finite number from an attribute's text, or None with a located problem."""
    try:
        value = float(text)
        if not math.isfinite(value):
            raise ValueError
        return value
    except ValueError:
        c.problem(where, f"{attribute}={text!r} is not a finite number", line)
        return None


def _where(pose, view, part, posed):
    text = (f"pose {pose.name!r} > " if posed else "") + f"view {view.name!r}"
    mirror_of = getattr(view, "mirror_of", None)
    if mirror_of is not None:
        text += f" (mirrored from view {mirror_of!r})"
    if part is not None:
        text += f" > part {part.name!r}"
        if mirror_of is not None:
            source = mirror_partner(part.name, [q.name for q in view.parts])
            text += f" (drawn as {source!r}" + (f", #{part.element}" if part.element else "") + f" in {mirror_of!r})"
        elif part.element and part.element != part.name:
            text += f" (#{part.element})"
    return text


def _did_you_mean(word, options):
    import difflib

    close = difflib.get_close_matches(word, list(options), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def outline_distance(geometry, height):
    """The largest distance between a drawn outline and the mesh boundary in that view, over the height.

    Both ways: every drawn point to the mesh's boundary, and every boundary
    vertex to the drawing.

    Returns
    -------
    distance : float
    """
    worst = 0.0
    for g in geometry.values():
        for key, loops in g.drawn.items():
            shape = g.shapes.get(key)
            if shape is None:
                continue
            boundary = [shape[l] for l in g.mesh.loops]
            drawn = [pts for pts, _ in loops]
            d1 = distance_to_loops(np.vstack(drawn), boundary).max()
            d2 = distance_to_loops(np.vstack(boundary), drawn).max()
            worst = max(worst, float(d1), float(d2))
    return worst / height
