"""A drawn part's loops as outlines and holes: their nesting, order, orientation and checks.

A part's subpaths are nested by its fill rule (`nest_loops`) once for each
drawing (`ImportState.nesting`); meshing, matching and the mirror readings
all read that one nesting: the outlines each followed by their holes, the
holes per outline (what two drawings of one part must share), and whether
the loops are simple.
"""
import numpy as np
import shapely
from shapely.geometry import LinearRing, Polygon

from toon25d.core import triangle_signed_areas

from .boundary_loops import nest_loops
from .drawing_records import DrawnPart
from .import_state import ImportState
from .outline_geometry import polygon_area
from .polygon_mesh import Mesh


def organize_loops(loops: list, polygons: list) -> list:
    """Loops nested into outlines and holes (`polygons`: their `nest_loops`), flattened in that order,
    oriented (outline ccw, holes cw), as (points, nodes, is_outline)."""
    out = []
    for outer, holes in polygons:
        for k, idx in enumerate([outer] + holes):
            pts, nodes = loops[idx]
            if (polygon_area(pts) > 0) != (k == 0):
                pts = np.vstack([pts[:1], pts[:0:-1]])
                nodes = np.concatenate([nodes[:1], nodes[:0:-1]])
            out.append((pts, nodes, k == 0))
    return out


def loop_structure(polygons: list) -> list:
    """Holes per outline: what two drawings of one part must share."""
    return [len(h) for _, h in polygons]


def mesh_structure(mesh: Mesh) -> list:
    """`loop_structure` of a mesh's boundary loops."""
    return loop_structure(nest_loops([mesh.vertices[loop] for loop in mesh.loops]))


def drawn_loops(state: ImportState, part: DrawnPart) -> list:
    """A drawn part's loops in model units as (points, nodes): outlines each followed by its holes, oriented."""
    loops = part.model_loops
    return [(pts, nodes) for pts, nodes, _ in organize_loops(loops, state.nesting(loops, part.fill_rule))]


def part_structure(state: ImportState, part: DrawnPart) -> list:
    """`loop_structure` of a drawn part's loops."""
    return loop_structure(state.nesting(part.model_loops, part.fill_rule))


def simple_loops(state: ImportState, where: str, line: int, loops: list, rule: str = "evenodd") -> bool:
    """Whether loops are simple: else located problems for loops that cross themselves or each other."""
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
                    at = f" near x={x + state.origin[0]:.1f}, y={-(y + state.origin[1]):.1f}"
                except ValueError:
                    pass
            state.problem(where, f"the outline crosses itself{at} (hint: Inkscape's Path > Union untangles it, "
                                 "or move the nodes so the outline does not cross)", line)
            ok = False
    if ok and len(loops) > 1:
        polygons = state.nesting(loops, rule)
        for outer, holes in polygons:
            poly = Polygon(loops[outer][0], [loops[h][0] for h in holes])
            shell = Polygon(loops[outer][0])
            if any(Polygon(loops[h][0]).equals(shell) for h in holes):
                # A subpath drawn again over its outline cancels it (even-odd, or windings +1 and -1).
                state.problem(where, "the shape fills nothing: a subpath is drawn again exactly over its outline "
                                     "(hint: delete the copy, e.g. with Path > Break Apart, then delete one of the "
                                     "two)", line)
                ok = False
            elif not poly.is_valid:
                reason = shapely.is_valid_reason(poly)
                state.problem(where, f"the outline's subpaths cross or touch each other ({reason})"
                                     " (hint: a hole must lie inside its outline without touching it)", line)
                ok = False
    return ok


def describe_structure(structure: list) -> str:
    outlines = len(structure)
    holes = sum(structure)
    text = f"{outlines} outline{'s' if outlines != 1 else ''}"
    return text + (f" with {holes} hole{'s' if holes != 1 else ''}" if holes else "")


def reversed_loops(drawn: list) -> list:
    """Drawn loops run the other way round, each from the same first point."""
    return [(np.vstack([pts[:1], pts[:0:-1]]), np.concatenate([nodes[:1], nodes[:0:-1]])) for pts, nodes in drawn]


def all_clockwise(vertices: np.ndarray, triangles: np.ndarray) -> bool:
    """Whether a shape is the mesh turned over (every triangle clockwise)."""
    return len(triangles) > 0 and bool(np.all(triangle_signed_areas(vertices, triangles) < 0))
