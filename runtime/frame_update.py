"""frame_update: the per-frame work of a player, rotation and time to every part's values.

`Player.update` takes a view (yaw, pitch, roll in degrees, or a matrix through
`Player.update_matrix`), a time and a mode, and returns a `Frame`: canonical
angles, the in-plane roll of the root, and the blended part values in the
`part_table` layout. The work is: canonical angles (a few `math` calls), the
1, 4 or 8 cells around the view (`view_cells`), the one or two poses around
the time (`pose_timeline`), then one gather and one dot product over at most 16
table rows into a preallocated buffer. No solver, no allocation beyond a few
small Python objects.
"""
import math
from typing import Optional

import numpy as np

from toon25d.file_format import part_table as pt
from toon25d.file_format.angles import canonical_angles, matrix_angles
from toon25d.file_format.pose_timeline import pose_shares
from toon25d.file_format.srgb import srgb_to_linear

from .character import Character

MODES = ("smooth", "limited")


class Frame:
    """One frame's values.

    The arrays are views into the `Player`'s buffers: the next `update`
    overwrites them (copy what you keep).

    Attributes
    ----------
    yaw, pitch, roll : float
        Canonical angles of the view, degrees.
    root_roll : float
        Degrees the whole character turns in-plane (the roll in "inPlane"
        files, else 0).
    mode : str
    time : float
    cells : list of (int, float)
        Grid cells and their weights.
    poses : list of (int, float)
        Poses and their weights.
    values : (P, F) float32 array
        Blended part values, `part_table` layout.
    """

    __slots__ = ("yaw", "pitch", "roll", "root_roll", "mode", "time", "cells", "poses", "values", "_player")

    def __init__(self, player: "Player", yaw: float, pitch: float, roll: float, root_roll: float, mode: str,
                 time: float, cells: list[tuple[int, float]], poses: list[tuple[int, float]],
                 values: np.ndarray) -> None:
        self._player = player
        self.yaw, self.pitch, self.roll, self.root_roll = yaw, pitch, roll, root_roll
        self.mode, self.time, self.cells, self.poses, self.values = mode, time, cells, poses, values

    def copy(self) -> "Frame":
        """A frame that keeps its values (not overwritten by the next update)."""
        return Frame(self._player, self.yaw, self.pitch, self.roll, self.root_roll, self.mode, self.time,
                     list(self.cells), list(self.poses), self.values.copy())

    # The engine-facing values (file-format.md section 3), decoded from `values`.
    @property
    def translation(self) -> np.ndarray:
        """(P, 3): node translations (anchor x, y; layer z)."""
        return self.values[:, pt.X:pt.Z + 1].astype(float)

    @property
    def part_roll(self) -> np.ndarray:
        """(P,): node rotations about +Z, degrees (the blend on the circle)."""
        return np.degrees(np.arctan2(self.values[:, pt.SIN], self.values[:, pt.COS]).astype(float))

    @property
    def weights(self) -> np.ndarray:
        """(P, T): morph weights (zero past each part's own targets)."""
        return self.values[:, pt.W0:pt.W0 + self._player.character.max_targets].astype(float)

    @property
    def color_srgb(self) -> np.ndarray:
        """(P, 4): blended sRGB color, straight alpha (alpha 0 where hidden)."""
        return self.values[:, pt.R:pt.A + 1].astype(float)

    @property
    def color_linear(self) -> np.ndarray:
        """(P, 4): the material colors (baseColorFactor), linear RGB, straight alpha."""
        return srgb_to_linear(self.color_srgb)

    @property
    def visible(self) -> np.ndarray:
        """(P,) bool: blended alpha over the file's hiddenAlpha."""
        return self.values[:, pt.A] > self._player.character.hidden_alpha

    def draw_order(self) -> np.ndarray:
        """Indices of the visible parts, farthest first (ties: source order, later on top)."""
        z = self.values[:, pt.Z]
        order = np.argsort(z, kind="stable")
        return order[self.visible[order]]

    def placed(self, i: int) -> np.ndarray:
        """(n_i, 2): part i's vertices in the root node's frame (before the root's in-plane roll).

        ``anchor + Rz(roll) @ (rest + sum_t w_t target_t)``: what the vertex
        shader computes, on the CPU, for tests and tools.
        """
        mesh = self._player.character.parts[i]
        v = self.values[i].astype(float)
        T = len(mesh.targets)
        shape = mesh.rest + np.tensordot(v[pt.W0:pt.W0 + T], mesh.targets, axes=1) if T else mesh.rest.copy()
        n = math.hypot(v[pt.COS], v[pt.SIN]) or 1.0
        c, s = v[pt.COS] / n, v[pt.SIN] / n
        return np.column_stack([c * shape[:, 0] - s * shape[:, 1] + v[pt.X], s * shape[:, 0] + c * shape[:, 1] + v[pt.Y]])

    def placed_in_view(self, i: int) -> np.ndarray:
        """(n_i, 2): part i's vertices with the root's in-plane roll applied (scene units)."""
        p = self.placed(i)
        if self.root_roll == 0.0:
            return p
        a = math.radians(self.root_roll)
        c, s = math.cos(a), math.sin(a)
        return np.column_stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]])


class Player:
    """Turns a view and a time into part values for a loaded character.

    Parameters
    ----------
    character : Character
    """

    MAX_ROWS = 16  # 8 cells (baked roll) x 2 poses

    def __init__(self, character: Character) -> None:
        self.character = character
        self.grid = character.grid
        self.table = pt.pack_tables(character)
        self.cells_per_pose = character.cell_count
        self.times = [p.time for p in character.poses]
        P, F = character.part_count, pt.row_width(character.max_targets)
        self.shape = (P, F)
        self._rows = np.zeros(self.MAX_ROWS, dtype=np.intp)
        self._w = np.zeros(self.MAX_ROWS, dtype=self.table.dtype)
        self._gather = np.zeros((self.MAX_ROWS, P * F), dtype=self.table.dtype)
        self._out = np.zeros(P * F, dtype=self.table.dtype)
        self.values = self._out.reshape(P, F)

    def update(self, yaw: float, pitch: float, roll: float, time: float = 0.0, mode: str = "smooth") -> Frame:
        """The part values for a view.

        Parameters
        ----------
        yaw, pitch, roll : float
            Degrees, any range (brought to canonical angles).
        time : float
            Seconds (poses); ignored with one pose.
        mode : {"smooth", "limited"}

        Returns
        -------
        frame : Frame
        """
        return self._update(*canonical_angles(yaw, pitch, roll), time, mode)

    def update_matrix(self, R: np.ndarray, time: float = 0.0, mode: str = "smooth") -> Frame:
        """Like `update`, from a (3, 3) rotation (character to camera)."""
        return self._update(*matrix_angles(R), time, mode)

    def _update(self, yaw, pitch, roll, time, mode):
        grid = self.grid
        if grid.roll_mode == "inPlane":
            root_roll = roll
        else:
            root_roll = 0.0
        if mode == "smooth":
            cells = grid.smooth(yaw, pitch, roll)
        elif mode == "limited":
            cells = grid.limited(yaw, pitch, roll)
            if grid.roll_mode == "inPlane":  # the roll snaps too (the limited-style camera)
                step = grid.yaw.step
                root_roll = math.floor(roll / step + 0.5) * step
        else:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        poses = pose_shares(time, self.times, self.character.loop, self.character.duration) \
            if len(self.times) > 1 else [(0, 1.0)]
        n = 0
        rows, w = self._rows, self._w
        C = self.cells_per_pose
        for p, u in poses:
            base = p * C
            for k, c in cells:
                rows[n] = base + k
                w[n] = u * c
                n += 1
        if n == 1:
            self._out[:] = self.table[rows[0]]
        else:
            g = self._gather[:n]
            np.take(self.table, rows[:n], axis=0, out=g)
            np.dot(w[:n], g, out=self._out)
        return Frame(self, yaw, pitch, roll, root_roll, mode, time, cells, poses, self.values)

    def view_weights(self, frame: Frame) -> list[tuple[str, float]]:
        """The eq. 3 view weights at a frame (the file's table, blended like the rest).

        Returns
        -------
        weights : list of (str, float)
            (key view name, weight) for the key views of the frame's poses,
            each scaled by its pose's share.
        """
        out = []
        for p, u in frame.poses:
            pose = self.character.poses[p]
            if not pose.key_views:
                continue
            w = sum(c * pose.view_weights[k] for k, c in frame.cells)
            out += [(self.character.key_views[j].name, float(u * wj)) for j, wj in zip(pose.key_views, w)]
        return out

    def nearest_key_view(self, frame: Frame) -> Optional[str]:
        """Name of the key view with the largest weight at a frame (None without key views)."""
        w = self.view_weights(frame)
        return max(w, key=lambda nw: nw[1])[0] if w else None
