"""edit_state: what an edit session holds, per part and per pose, key view and part.

The state is per pose, per key view, per part an `Entry`: the part's placed vertices in that
view, its given anchor (or None: the area centroid), its own color (or None: the part's),
per-view depth, depth offset, line width and hidden and mirrored flags; and per part a
`PartInfo`. Both are frozen and never changed in place: an edit puts a new one, so undo keeps
the old objects and restores them (`edit_history`).
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class Entry:
    """One part in one key view.

    Attributes
    ----------
    vertices : (n, 2) array
        Placed, model units.
    anchor : (2,) array or None
        A given 2D anchor, or None for the area-weighted centroid.
    color : (4,) array or None
        The view's own sRGB straight-alpha color, or None for the part's.
    depth : float or None
    hidden : bool
    depth_offset : float or None
        Added to the 3D anchor's depth in this view (``depth_offset``), or None where not given.
    line_width : float or None
        Line art's stroke width in this view (``line_width``), or None for the part's own.
    mirrored : bool
        Drawn turned over in this view (``mirrored``): every triangle clockwise.
    keys : tuple of str
        The keys of the entry's JSON as read, in order: an edited entry is written in that order.
    source : dict or None
        The entry's JSON as read, while the session has not changed it.
    """

    vertices: np.ndarray
    anchor: Optional[np.ndarray] = None
    color: Optional[np.ndarray] = None
    depth: Optional[float] = None
    hidden: bool = False
    depth_offset: Optional[float] = None
    line_width: Optional[float] = None
    mirrored: bool = False
    keys: tuple[str, ...] = ()
    source: Optional[dict] = None


@dataclass
class EditView:
    """A key view: name, rotation and one `Entry` per part."""

    name: str
    rotation: np.ndarray
    entries: list[Entry]
    source: Optional[dict] = None  # the view's JSON as read (None for a view the session added)


@dataclass
class EditPose:
    """A pose: name, time and its key views (`EditView`)."""

    name: str
    time: float
    views: list[EditView]
    source: Optional[dict] = None  # the pose's JSON as read (None in a document without poses)


@dataclass(frozen=True)
class PartInfo:
    """What a part is in every view.

    Attributes
    ----------
    name : str
    color : (4,) array
    depth_bias : float
    triangles : (F, 3) int array
    vertex_colors : (n, 4) array or None
        The mesh's per-vertex colors (a gradient fill), or None.
    line : dict or None
        The part's line art record (`toon25d.core.Part.line`), or None.
    source : dict or None
        The part's JSON as read (written back as it is, but for what the session changed).
    """

    name: str
    color: np.ndarray
    depth_bias: float
    triangles: np.ndarray
    source: Optional[dict] = None
    vertex_colors: Optional[np.ndarray] = None
    line: Optional[dict] = None
