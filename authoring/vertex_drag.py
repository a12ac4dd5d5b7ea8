"""vertex_drag: dragging one vertex of a part in a key view, the part following as rigidly as possible.

The drag factors the part's as-rigid-as-possible system once, at the press (`arap_deform`), so
each mouse move is back-substitutions only (a few local-global iterations); the release records
the result as one edit.
"""
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional

import numpy as np

from .arap_deform import ArapDeform, arap_deform_precompute

if TYPE_CHECKING:  # (for the annotations only: the session module imports nothing from here)
    from .edit_session import EditSession


def drag_vertex_precompute(session: "EditSession", pose: int, view: int, part: int, vertex: int,
                           pins: Collection[int] | None = None, radius: float = 0.5) -> "VertexDrag":
    """Start dragging one vertex of a part in a key view: the part follows as rigidly as possible.

    Parameters
    ----------
    session : EditSession
    pose, view, part, vertex : int
    pins : collection of int, optional
        Vertices that stay put (the artist's pins). Without any, every vertex
        farther from the dragged one than `radius` times the part's size stays
        put, so a drag bends the part near the handle; with a radius past the
        part's size nothing else is held and the drag moves the part whole.
    radius : float

    Returns
    -------
    drag : VertexDrag
    """
    e = session.entry(pose, view, part)
    rest = e.vertices
    triangles = session.parts[part].triangles
    fixed = sorted(set(int(k) for k in pins) - {int(vertex)}) if pins is not None else []
    if not fixed:
        size = float(np.ptp(rest, axis=0).max())
        far = np.linalg.norm(rest - rest[vertex], axis=1) > radius * size
        fixed = [int(k) for k in np.flatnonzero(far)]
    handles = np.array([int(vertex)] + fixed)
    deform = arap_deform_precompute(rest, triangles, handles)
    return VertexDrag(session, (pose, view, part), int(vertex), rest, deform)


@dataclass
class VertexDrag:
    """A vertex drag in progress (`drag_vertex_precompute`): `move` previews, `commit` makes one undo step."""

    session: "EditSession"
    key: tuple[int, int, int]
    vertex: int
    rest: np.ndarray
    deform: ArapDeform
    vertices: Optional[np.ndarray] = None

    def move(self, target: Sequence[float], iterations: int = 8) -> np.ndarray:
        """The part's vertices with the dragged vertex at `target` (model units)."""
        pins = self.rest[self.deform.pinned].copy()
        pins[np.searchsorted(self.deform.pinned, self.vertex)] = np.asarray(target, dtype=float)
        self.vertices = self.deform.solve(pins, iterations=iterations, initial=self.vertices)
        return self.vertices

    def commit(self) -> None:
        """Record the drag as one edit (nothing when it never moved)."""
        if self.vertices is not None:
            self.session.set_vertices(*self.key, self.vertices, name="drag vertex")
