"""toon25d.authoring: how artists make models.

Drawings (SVG) to source models and back, outline meshing, matching a view's
outline onto a part's mesh, mirroring views, and as-rigid-as-possible
deformation with pinned vertices. It may use `toon25d.core`; only the command
line imports it.

- `import_drawing(path or bytes, ImportOptions)`: a drawing into a validated
  model (`ImportResult`); every problem is a located `DrawingError` (its problems and warnings
  carry a ``code``: the command line turns codes into advice in terms of its flags).
- `export_svg(model)`: any model as a drawing that imports back the same.
- `outline_mesh`, `polygon_mesh`: outlines (holes allowed) to well-shaped meshes.
- `match_outline`: a newly drawn outline laid onto an existing mesh.
- `arap_deform_precompute(...).solve(...)`: ARAP with pinned vertices.
"""
from .arap_deform import ArapDeform, arap_deform_precompute
from .import_options import ImportOptions
from .mirror_views import mirror_partner
from .errors import DrawingError, DrawingProblem, DrawingWarning
from .export_svg import export_svg
from .import_drawing import ImportResult, import_drawing
from .match_outline import MatchError, match_outline
from .outline_geometry import counter_clockwise, polygon_area, resample_closed
from .polygon_mesh import Mesh, MeshingError, outline_mesh, polygon_mesh

__all__ = ["ArapDeform", "DrawingError", "DrawingProblem", "DrawingWarning", "ImportOptions", "ImportResult", "MatchError",
           "Mesh", "MeshingError", "arap_deform_precompute", "counter_clockwise", "export_svg", "import_drawing",
           "match_outline", "mirror_partner", "outline_mesh", "polygon_area", "polygon_mesh", "resample_closed"]
