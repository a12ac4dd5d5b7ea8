"""The drawing reader's output: a drawing's poses, views, parts and strokes as drawn (no meshing).

`read_svg` fills these records from an SVG; the import's steps
(`drawing_to_document`) read them and add what they work out (`model_loops`,
mirrored views, inferred parts).
"""
from dataclasses import dataclass, field

import numpy as np


@dataclass
class DrawnPart:
    """One part as drawn in one view.

    Attributes
    ----------
    name : str
    element : str
        The element's id (or tag) for messages.
    line : int or None
    loops : list of ((m, 2) array, (m,) bool array)
        Every closed subpath: dense points (page units, y up) and node marks.
    color : (4,) array
        sRGB straight alpha, 0..1.
    hidden : bool
    data : dict
        The element's ``data-toon25d-*`` attributes (name without the prefix),
        with `matrix`, the element's 2x3 transform to page units (y up).
    order : int
        Stacking index in its view (0 is the back).
    model_loops : list or None
        `loops` moved to the model's origin (set by `drawing_to_document`).
    mirrored : bool
        Made by ``--mirror`` from another view's part.
    fill_rule : {"nonzero", "evenodd"}
    stroke : DrawnStroke or None
        The shape's stroke (its outline), if it has one.
    closed : list of bool or None
        A line part (a stroke without a fill): per entry of `loops`, whether
        that subpath is closed; None for a filled part.
    gradient : svg_gradients.PlacedGradient or None
        A gradient fill (then `color` is white with the fill's opacity).
    """

    name: str
    element: str
    line: int
    loops: list
    color: np.ndarray
    hidden: bool
    data: dict
    order: int
    model_loops: list = None
    mirrored: bool = False
    fill_rule: str = "nonzero"
    stroke: "DrawnStroke" = None
    closed: list = None
    gradient: object = None

    @property
    def is_line(self) -> bool:
        """A stroke without a fill: the part is its line."""
        return self.closed is not None


@dataclass(frozen=True)
class DrawnStroke:
    """A shape's stroke as drawn in one view.

    Attributes
    ----------
    width : float
        User units (the shape's transforms applied).
    color : (4,) array
        sRGB straight alpha: stroke color times stroke-opacity times the
        opacities of the shape and its groups.
    join : {"miter", "round", "bevel"}
    cap : {"butt", "round", "square"}
    miter_limit : float
    """

    width: float
    color: np.ndarray
    join: str = "miter"
    cap: str = "butt"
    miter_limit: float = 4.0


@dataclass
class DrawnView:
    """One view: its label, rotation and parts in document (back to front) order."""

    name: str
    angles: tuple
    preset: str
    element: str
    line: int
    parts: list = field(default_factory=list)
    mirror_of: str = None  # made by mirroring this view (--mirror, or a missing side view)


@dataclass
class DrawnPose:
    """A pose group (``pose NAME t=T``) or the whole drawing when it has no poses."""

    name: str
    time: float
    views: list
    element: str = ""
    line: int = None


@dataclass
class Drawing:
    """The raw record of an SVG drawing.

    Attributes
    ----------
    source : str
    poses : list of DrawnPose
    posed : bool
        Whether the drawing used pose groups.
    root : dict
        The root's ``data-toon25d-*`` attributes (name without the prefix).
    problems : list of DrawingProblem
        Errors found while reading.
    warnings : list of str
    inferred : list of (view name, part name)
        Parts a view leaves out (filled in by `drawing_to_document`).
    """

    source: str
    poses: list
    posed: bool
    root: dict
    problems: list
    warnings: list
    inferred: list = field(default_factory=list)
