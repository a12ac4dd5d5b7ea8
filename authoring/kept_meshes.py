"""What `export-svg` keeps on an element: a part's mesh and a view's vertices, read back.

An element exported by `export-svg` carries its part's mesh (``data-toon25d-mesh``)
and each view's vertices (``data-toon25d-vertices``): an outline that is
unchanged keeps them exactly (`same_loops`), so a model survives a round trip
through a drawing editor vertex for vertex.
"""
from typing import Optional

import numpy as np

from toon25d.core import triangle_signed_areas

from .boundary_loops import MAX_LOOPS, LoopLimitError, boundary_loops, nest_loops
from .drawing_records import DrawnPart
from .import_state import ImportState
from .polygon_mesh import MAX_MESH_VERTICES, Mesh

# An outline within this fraction of the drawing's height of a kept mesh's
# boundary is "unchanged": far below a pixel, far above the 8 significant
# digits that editors such as Inkscape write coordinates with.
UNCHANGED = 1e-5


def kept_mesh(state: ImportState, part: DrawnPart, origin: np.ndarray, where: str) -> Optional[Mesh]:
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
        vertices = parse_points(vtext, part.data["matrix"]) - origin
        if len(vertices) > MAX_MESH_VERTICES:
            raise _KeptMeshTooLarge
        triangles = np.array([[int(i) for i in t.split(",")] for t in ttext.split()], dtype=np.int64)
        if triangles.ndim != 2 or triangles.shape[1] != 3 or triangles.min() < 0 or triangles.max() >= len(vertices):
            raise ValueError
        if len(np.unique(triangles)) != len(vertices):
            raise ValueError
    except _KeptMeshTooLarge:
        state.warnings.append(f"{where}: data-toon25d-mesh has over {MAX_MESH_VERTICES:,} vertices, the mesher's "
                              "limit; the part is meshed anew")
        return None
    except (ValueError, KeyError, IndexError, OverflowError):  # OverflowError: an index too large for int64
        state.warnings.append(f"{where}: data-toon25d-mesh does not parse; the part is meshed anew")
        return None
    if np.any(triangle_signed_areas(vertices, triangles) <= 0):
        return None
    loops = boundary_loops(triangles)
    # Order the loops as the outline's subpaths are ordered (outlines, each followed by its holes).
    try:
        polygons = nest_loops([vertices[loop] for loop in loops])
    except LoopLimitError:
        state.warnings.append(f"{where}: data-toon25d-mesh has over {MAX_LOOPS:,} boundary loops, the limit; the part "
                              "is meshed anew")
        return None
    ordered = [loops[i] for outer, holes in polygons for i in [outer] + holes]
    params = [np.arange(len(loop), dtype=float) for loop in ordered]
    return Mesh(vertices, triangles, sum(len(loop) for loop in ordered), ordered, params)


class _KeptMeshTooLarge(ValueError):
    """A ``data-toon25d-mesh`` over `MAX_MESH_VERTICES`."""


def parse_points(text: str, matrix: np.ndarray) -> np.ndarray:
    """Points written ``x,y x,y ...`` in an element's own units, through its 2x3 `matrix` to page units."""
    values = np.array([float(v) for v in text.replace(",", " ").split()], dtype=float)
    if len(values) % 2 or not np.all(np.isfinite(values)):
        raise ValueError
    pts = values.reshape(-1, 2)
    return pts @ matrix[:, :2].T + matrix[:, 2]


def same_loops(mesh: Mesh, drawn: list, vertices: np.ndarray, height: float) -> bool:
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
