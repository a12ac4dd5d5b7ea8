"""A part's geometry as the import builds it: its mesh, its line strip, its vertices in every view."""
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .outline_geometry import distance_to_loops
from .outline_nesting import all_clockwise, mesh_structure
from .polygon_mesh import Mesh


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

    @cached_property
    def structure(self) -> list:
        """Holes per outline of the mesh's boundary (`outline_nesting.loop_structure`), found once."""
        return mesh_structure(self.mesh)


def turned_over(g: "PartGeometry", key: tuple) -> bool:
    """Whether a part's shape in a view is its mesh turned over: written ``"mirrored": true`` in the document."""
    return all_clockwise(g.shapes[key], g.mesh.triangles)


def outline_distance(geometry: dict, height: float) -> float:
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
            boundary = [shape[loop] for loop in g.mesh.loops]
            drawn = [pts for pts, _ in loops]
            d1 = distance_to_loops(np.vstack(drawn), boundary).max()
            d2 = distance_to_loops(np.vstack(boundary), drawn).max()
            worst = max(worst, float(d1), float(d2))
    return worst / height
