"""view_camera: the matrices that take the root node's frame to the screen (pure numpy).

The file's orthographic camera looks down -Z; `camera_matrices` fits its
view rectangle into an image of any aspect (the whole rectangle stays visible,
the longer side gains room), optionally zoomed and panned. The root node turns
by the in-plane roll (files in "inPlane" roll mode) about its origin.
"""
import math
from typing import Optional, Sequence

import numpy as np

from .character import Character
from .frame_update import Frame


def ortho(xmag: float, ymag: float, znear: float, zfar: float) -> np.ndarray:
    """(4, 4) glTF orthographic projection."""
    m = np.eye(4)
    m[0, 0] = 1.0 / xmag
    m[1, 1] = 1.0 / ymag
    m[2, 2] = 2.0 / (znear - zfar)
    m[2, 3] = (zfar + znear) / (znear - zfar)
    return m


def root_matrix(character: Character, roll_degrees: float = 0.0) -> np.ndarray:
    """(4, 4): the root node's matrix with its rotation set to `roll_degrees` about +Z."""
    a = math.radians(roll_degrees)
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, :3] *= character.root_scale[None, :]
    m[:3, 3] = character.root_translation
    return m


class ViewCamera:
    """Projection and view for an image of a given size.

    Parameters
    ----------
    character : Character
    size : (int, int)
        Image width and height, pixels.
    zoom : float
        Magnification over the file's camera (2 shows half the width).
    pan : (float, float)
        Scene units the view center moves (x right, y up).
    frame : (center, half) or None
        Instead of the file's camera: a square of half size `half` around
        `center` (scene units), fitted like the camera's rectangle.
    """

    def __init__(self, character: Character, size: Sequence[int], zoom: float = 1.0,
                 pan: Sequence[float] = (0.0, 0.0), frame: Optional[tuple[np.ndarray, float]] = None) -> None:
        cam = character.camera
        self.character = character
        self.size = (int(size[0]), int(size[1]))
        w, h = self.size
        world = cam.world.copy()
        xmag, ymag = cam.xmag, cam.ymag
        if frame is not None:
            center, half = frame
            world[:2, 3] = center
            xmag = ymag = half
        aspect = w / h
        if aspect >= xmag / ymag:
            xmag = ymag * aspect
        else:
            ymag = xmag / aspect
        self.xmag, self.ymag = xmag / zoom, ymag / zoom
        world[0, 3] += pan[0]
        world[1, 3] += pan[1]
        self.projection_view = ortho(self.xmag, self.ymag, cam.znear, cam.zfar) @ np.linalg.inv(world)
        self._cached = None

    def mvp(self, roll_degrees: float = 0.0) -> np.ndarray:
        """(4, 4) projection @ view @ root (with the in-plane roll)."""
        return self.projection_view @ root_matrix(self.character, roll_degrees)

    def mvp_bytes(self, roll_degrees: float = 0.0) -> bytes:
        """`mvp` as 64 bytes, column-major float32 (a GLSL mat4 uniform); the last one is cached
        (the roll rarely changes from frame to frame)."""
        if self._cached is None or self._cached[0] != roll_degrees:
            self._cached = (roll_degrees, self.mvp(roll_degrees).T.astype(np.float32).tobytes())
        return self._cached[1]

    def to_pixels(self, points: np.ndarray, roll_degrees: float = 0.0, z: float = 0.0) -> np.ndarray:
        """(n, 2) points in the root node's frame -> (n, 2) pixel coordinates (x right, y down)."""
        p = np.asarray(points, dtype=float)
        hom = np.column_stack([p, np.full(len(p), z), np.ones(len(p))]) @ self.mvp(roll_degrees).T
        w, h = self.size
        return np.column_stack([(hom[:, 0] + 1.0) * 0.5 * w, (1.0 - hom[:, 1]) * 0.5 * h])

    def pixels_per_unit(self) -> float:
        """Pixels per scene unit (the same on both axes)."""
        return self.size[1] / (2.0 * self.ymag)


def fit_frame(frame: Frame, character: Character, margin: float = 0.05) -> tuple[np.ndarray, float]:
    """(center, half): a square around the visible parts of a frame (in-plane roll applied)."""
    pts = [frame.placed_in_view(i) for i in np.flatnonzero(frame.visible)]
    if not pts:
        return np.zeros(2), character.height / 2
    allp = np.concatenate(pts) * character.root_scale[:2] + character.root_translation[:2]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    half = max(float((hi - lo).max()) / 2.0, 1e-6) * (1.0 + margin)
    return (lo + hi) / 2.0, half
