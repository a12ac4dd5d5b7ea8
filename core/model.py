"""The source model as plain arrays: what `read_model` returns and the solver takes.

Nothing here does I/O; every array is already validated.
"""
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Part:
    """A layered 2D part.

    Attributes
    ----------
    name : str
    color : (4,) array
        sRGB, straight alpha, 0..1: the part's default color.
    depth_bias : float
        Added to the part's depth in every view.
    vertices : (n, 2) array
        The shape in the base view (model units, y up).
    triangles : (F, 3) int array
        Counter-clockwise in the base view; the same in every view.
    vertex_colors : (n, 4) array or None
        sRGB, straight alpha, 0..1: a color per vertex (a gradient fill), which
        the part's color multiplies in every view; None for a flat part.
    line : dict or None
        Line art (a stroke drawn as this strip mesh): ``width`` (model units,
        in the base view), ``join``, ``cap``, ``miter_limit``; ``of``: the
        filled part it outlines; or, for a line of its own, ``closed`` and
        ``samples`` per subpath. Only `export-svg` reads it: to everything
        else the part is a mesh like any other.
    """

    name: str
    color: np.ndarray
    depth_bias: float
    vertices: np.ndarray
    triangles: np.ndarray
    vertex_colors: np.ndarray = None
    line: dict = None


@dataclass(frozen=True)
class KeyView:
    """A key view: one rotation and every part's drawing in it.

    Attributes
    ----------
    name : str
    rotation : (3, 3) array
        Model to camera.
    yaw, pitch, roll : float
        `rotation` as Euler angles in degrees (R = Rz(roll) Rx(pitch) Ry(yaw), model to camera).
    shapes : list of P (n_i, 2) arrays
        Every part's vertices in this view.
    anchors : (P, 2) array
        2D anchors v_j (given, or the area-weighted centroid).
    colors : (P, 4) array
        sRGB straight alpha; alpha is 0 where the part is hidden.
    depths : (P,) array
        Per-view depths, NaN where the part gives none.
    hidden : (P,) bool array
    depth_offsets : (P,) array or None
        Added to each part's 3D-anchor depth in this view (the solver blends
        them with the view weights); 0 for parts that give none.
    line_widths : (P,) array or None
        Line art's stroke width in this view (model units), NaN for other parts.
    """

    name: str
    rotation: np.ndarray
    yaw: float
    pitch: float
    roll: float
    shapes: list
    anchors: np.ndarray
    colors: np.ndarray
    depths: np.ndarray
    hidden: np.ndarray
    line_widths: np.ndarray = None
    depth_offsets: np.ndarray = None


@dataclass(frozen=True)
class Pose:
    """A set of key views at one time of an animation."""

    name: str
    time: float
    views: list


@dataclass(frozen=True)
class Model:
    """A whole source model.

    Attributes
    ----------
    name : str
    alpha : float
        Exponent of eq. (3), negative.
    parts : list of Part
    poses : list of Pose
        A model without poses has one pose, named after `base_view`'s model,
        at time 0.
    base_view : str
        Name of the view whose shapes are the parts' meshes.
    loop : bool
        Whether time wraps from the last pose to the first.
    duration : float
        The period of a looping animation (time from the first pose until it
        comes round again); for a non-looping one, last time minus first.
    posed : bool
        Whether the source file used ``"poses"``.
    """

    name: str
    alpha: float
    parts: list
    poses: list
    base_view: str
    loop: bool = False
    duration: float = 0.0
    posed: bool = False
    source: str = field(default="", compare=False)

    @property
    def base_index(self) -> int:
        """Index in the first pose of the base view: the one `base_view` names, else the first."""
        names = [v.name for v in self.poses[0].views]
        return names.index(self.base_view) if self.base_view in names else 0

    @property
    def base_key_view(self) -> KeyView:
        """The base view (of the first pose): its drawing is the rest shape of every part."""
        return self.poses[0].views[self.base_index]

    @property
    def key_views(self) -> list[KeyView]:
        """The first pose's key views (all of a model without poses)."""
        return self.poses[0].views

    @property
    def height(self) -> float:
        """Height of the base-view drawing, over all parts (model units)."""
        ys = np.concatenate([p.vertices[:, 1] for p in self.parts])
        return float(ys.max() - ys.min())
