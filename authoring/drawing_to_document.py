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

The steps, each in a module of its own, share one `ImportState` (the drawing's
copy, the problems and warnings):

* `drawn_layers`: the views and parts checked, the origin, the loops in model units;
* `mirror_views`: views made by mirroring (asked for, or the missing side);
* `part_meshes`: every part meshed (`kept_meshes`, `line_parts`) and every view
  matched onto it (`match_view`); `mirror_correspondence` for mirrored views;
* `model_document`: the document, with `infer_missing`, `stack_as_drawn` and the
  outline parts (`line_parts.add_outlines`).
"""
from dataclasses import dataclass

from .drawing_records import Drawing
from .drawn_layers import drawn_layers
from .import_options import DEPTH_MODES, ImportOptions
from .import_state import MAX_MODEL_VERTICES, MAX_VIEW_VERTICES, ImportState
from .infer_missing import FACING_DEPTH, InferredPart
from .line_parts import outline_name
from .mirror_views import mirror_correspondence, mirror_missing_side, mirror_partner, mirror_views, side_pairing
from .model_document import model_document
from .part_geometry import LineGeometry, PartGeometry, outline_distance
from .part_meshes import mesh_parts

__all__ = ["Conversion", "DEPTH_MODES", "FACING_DEPTH", "ImportOptions", "InferredPart", "LineGeometry",
           "MAX_MODEL_VERTICES", "MAX_VIEW_VERTICES", "PartGeometry", "convert_drawing", "drawing_to_document",
           "mirror_partner", "outline_distance", "outline_name", "side_pairing"]


@dataclass
class Conversion:
    """What `convert_drawing` made of a drawing.

    Attributes
    ----------
    document : dict or None
        The ``*.toon.json`` document (not validated yet), None where a problem stopped it.
    geometry : dict
        Part name -> PartGeometry (for the import report), for the parts done.
    problems : list of DrawingProblem
        Empty when the document is complete.
    drawing : drawing_records.Drawing
        The drawing as converted (a copy: the caller's is not changed): its parts' loops in model
        units, the views made by mirroring added, its ``warnings`` (the reader's, then the
        conversion's) and ``inferred`` parts (`InferredPart`).
    """

    document: dict
    geometry: dict
    problems: list
    drawing: object

    @property
    def warnings(self) -> list:
        return self.drawing.warnings

    @property
    def inferred(self) -> list:
        return self.drawing.inferred


def convert_drawing(drawing: Drawing, options: ImportOptions = None) -> Conversion:
    """Convert a read drawing into a source-format document, leaving the drawing as it is.

    Parameters
    ----------
    drawing : drawing_records.Drawing
        Without problems.
    options : ImportOptions, optional

    Returns
    -------
    conversion : Conversion
    """
    options = ImportOptions() if options is None else options
    state = ImportState(drawing, options)
    layers = drawn_layers(state)
    if layers is None:
        return Conversion(None, {}, state.problems, state.drawing)
    for src, dst in options.mirror:
        mirror_views(state, layers, src, dst)
    if options.auto_mirror and not options.mirror and \
            (state.drawing.root.get("mirror") or "").strip().lower() != "none":
        mirror_missing_side(state, layers)
    if state.problems:
        return Conversion(None, {}, state.problems, state.drawing)
    geometry = mesh_parts(state, layers)
    if state.problems:
        return Conversion(None, geometry, state.problems, state.drawing)
    mirror_correspondence(layers.poses, layers.base_index, geometry, layers.height)
    document = model_document(state, layers.poses, layers.base_index, layers.part_names, geometry, layers.origin,
                              layers.height)
    return Conversion(document, geometry, state.problems, state.drawing)


def drawing_to_document(drawing: Drawing, options: ImportOptions = None) -> tuple:
    """Build the source-format document of a drawing (`convert_drawing`, less its warnings).

    Parameters
    ----------
    drawing : drawing_records.Drawing
        Without problems; not changed.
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
    conversion = convert_drawing(drawing, options)
    return conversion.document, conversion.geometry, conversion.problems
