"""What one drawing's import builds up as it goes: its problems, warnings, inferred parts, limits.

`ImportState` owns everything the import changes: a copy of the drawing (its
poses, views and parts, so that the model-unit loops and the mirrored views
it adds never reach the caller's drawing), the located problems and the
warnings, the parts left out of views, and the vertex count against the
model's limits. The steps of the import (`drawn_layers`, `mirror_views`,
`part_meshes`, `match_view`, `model_document` ...) take it as their first
argument and read or add to it; nothing else is shared between them.
"""
import math
from dataclasses import replace
from typing import Optional

import numpy as np


from .boundary_loops import nest_loops
from .drawing_records import Drawing, DrawnPart, DrawnPose, DrawnView
from .errors import DrawingProblem, DrawingWarning
from .import_options import ImportOptions
from .mirror_views import mirror_partner

# Vertices of all the parts' meshes together, and those times the key views (every view holds every
# vertex: the model's size): the mesher's own limit is one mesh's. Meshing costs about 0.7 ms a
# vertex and a view's matching about 0.04 ms; the largest sample has 3,438 vertices, 27,504 in all
# its views (parade).
MAX_MODEL_VERTICES = 32_768
MAX_VIEW_VERTICES = 262_144


class ImportState:
    """One import's drawing (a copy) and what it found so far.

    Parameters
    ----------
    drawing : drawing_records.Drawing
        Not changed: its poses, views and parts are copied (the parts' loops, data and
        strokes are shared, and never written to).
    options : ImportOptions

    Attributes
    ----------
    drawing : drawing_records.Drawing
        The copy: its ``warnings`` and ``inferred`` are this state's lists.
    options : ImportOptions
    problems : list of DrawingProblem
    warnings : list of str
        The drawing's own warnings first (a failed import reports them too), then the import's.
    inferred : list of InferredPart
    origin : (2,) array
        The model's origin in page units (y up).
    vertices : int
        Vertices in the meshes of the parts done.
    vertex_limit : int
        `MAX_MODEL_VERTICES`, lowered for many key views (`MAX_VIEW_VERTICES`).
    over_limit : bool
        Set when a part's mesh would pass `vertex_limit`: every part after it would too.
    """

    def __init__(self, drawing: Drawing, options: ImportOptions) -> None:
        self.options = options
        self.problems = []
        self.warnings = list(drawing.warnings)
        self.inferred = []
        poses = [replace(pose, views=[replace(view, parts=[replace(part) for part in view.parts])
                                      for view in pose.views]) for pose in drawing.poses]
        self.drawing = replace(drawing, poses=poses, warnings=self.warnings, inferred=self.inferred)
        self.origin = np.zeros(2)
        self.vertices = 0
        self.vertex_limit = MAX_MODEL_VERTICES
        self.over_limit = False
        self._nestings = {}

    def problem(self, where: str, message: str, line: int = None, code: str = "", **data: object) -> None:
        """Record a located problem (`code` and `data` let the command line add its own advice)."""
        self.problems.append(DrawingProblem(self.drawing.source, where, message, line, code, data))

    def warn(self, message: str, code: str, **data: object) -> None:
        """Record a warning that has a code (the command line may word its hint in terms of its flags)."""
        self.warnings.append(DrawingWarning(message, code, data))

    def where(self, pose: DrawnPose, view: DrawnView, part: Optional[DrawnPart]) -> str:
        """``pose 'walk' > view 'right' > part 'ear_l' (#path12)``: a view or part as messages name it."""
        return where_of(pose, view, part, self.drawing.posed)

    def base_view(self) -> DrawnView:
        """The base view of the first pose (``data-toon25d-base``, else the first view)."""
        base_name = self.drawing.root.get("base")
        views = self.drawing.poses[0].views
        return next((v for v in views if v.name == base_name), views[0])

    def nesting(self, loops: list[tuple[np.ndarray, np.ndarray]], rule: str = "evenodd") -> list[tuple[int, list[int]]]:
        """`nest_loops` of a part's (points, nodes) loops, found once for each list of loops.

        Every step that reads a drawn part's outlines and holes (meshing, matching, the mirror
        readings) asks for the same nesting of the same loops: it is kept by the list's identity
        (the lists live as long as the state's drawing).
        """
        key = (id(loops), rule)
        found = self._nestings.get(key)
        if found is None or found[0] is not loops:
            found = (loops, nest_loops([pts for pts, _ in loops], rule))
            self._nestings[key] = found
        return found[1]

    def limit_vertices(self, views: int) -> None:
        """Lower `vertex_limit` for a model of `views` key views (every view holds every vertex)."""
        self.vertex_limit = min(MAX_MODEL_VERTICES, MAX_VIEW_VERTICES // views)

    def within_vertex_limit(self, where: str, line: int, count: float) -> bool:
        """Whether a part's mesh of about `count` vertices keeps the model within `vertex_limit`
        (an estimate past counting is left to the mesher, which names an edge length that fits)."""
        total = self.vertices + count
        if total <= self.vertex_limit or not math.isfinite(total):
            return True
        views = "" if self.vertex_limit == MAX_MODEL_VERTICES else \
            f" ({MAX_VIEW_VERTICES:,} vertices in all its key views together)"
        hint = "a longer edge length, or fewer parts or views"
        self.problem(where, f"the model's meshes would have about {total:,.0f} vertices with this part's, over the "
                            f"limit of {self.vertex_limit:,}{views} (hint: {hint})", line, "import.model_vertices",
                     hint=hint)
        self.over_limit = True
        return False

    def number(self, text: str, where: str, attribute: str, line: int = None) -> Optional[float]:
        """A finite number from an attribute's text, or None with a located problem."""
        try:
            value = float(text)
            if not math.isfinite(value):
                raise ValueError
            return value
        except ValueError:
            self.problem(where, f"{attribute}={text!r} is not a finite number", line)
            return None


def where_of(pose: DrawnPose, view: DrawnView, part: Optional[DrawnPart], posed: bool) -> str:
    """Where a view (`part` None) or a part in it is, as messages say it."""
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
