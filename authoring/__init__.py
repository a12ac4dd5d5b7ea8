"""toon25d.authoring: how artists make models.

Drawings (SVG) to source models and back, outline meshing, matching a view's
outline onto a part's mesh, mirroring views, and as-rigid-as-possible
deformation with pinned vertices. It may use `toon25d.core`; only the command
line imports it.
"""
from .errors import DrawingError, DrawingProblem
from .outline_geometry import counter_clockwise, polygon_area, resample_closed
from .polygon_mesh import Mesh, MeshingError, outline_mesh, polygon_mesh
from .drawing_to_document import ImportOptions, mirror_partner
from .import_drawing import ImportResult, import_drawing
