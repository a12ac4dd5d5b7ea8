"""view_cells: which baked cells a view reads, and with what weights (file-format.md 2.2, 2.3).

Pure Python over floats: a frame calls this once, so it avoids numpy's
per-call overhead. `GridAxes` is the grid description from the file; its axes
are `toon25d.file_format.grid_axis.ScalarAxis` (uniform or refined).
"""
from dataclasses import dataclass

from toon25d.file_format.grid_axis import ScalarAxis


@dataclass(frozen=True)
class GridAxes:
    """The view grid: three axes, cell order yaw, pitch, roll (roll fastest).

    Attributes
    ----------
    yaw, pitch, roll : ScalarAxis
    roll_mode : str
        "baked" (roll is a grid axis) or "inPlane" (roll 0 only; the player
        turns the whole character by the roll).
    """

    yaw: ScalarAxis
    pitch: ScalarAxis
    roll: ScalarAxis
    roll_mode: str

    @property
    def count(self) -> int:
        return self.yaw.count * self.pitch.count * self.roll.count

    def index(self, i_yaw: int, i_pitch: int, i_roll: int = 0) -> int:
        return (i_yaw * self.pitch.count + i_pitch) * self.roll.count + i_roll

    def cell_angles(self, k: int) -> tuple[float, float, float]:
        """(yaw, pitch, roll) of cell k, degrees."""
        i_roll = k % self.roll.count
        rest = k // self.roll.count
        return self.yaw.value(rest // self.pitch.count), self.pitch.value(rest % self.pitch.count), \
            self.roll.value(i_roll)

    def limited(self, yaw: float, pitch: float, roll: float) -> list[tuple[int, float]]:
        """Limited mode: [(k, 1.0)], the nearest cell to canonical angles."""
        i_roll = self.roll.nearest(roll) if self.roll_mode == "baked" else 0
        return [(self.index(self.yaw.nearest(yaw), self.pitch.nearest(pitch), i_roll), 1.0)]

    def smooth(self, yaw: float, pitch: float, roll: float) -> list[tuple[int, float]]:
        """Smooth mode: the 4 (8 with a baked roll) surrounding cells and their multilinear weights.

        Returns
        -------
        cells : list of (int, float)
            Cell indices and weights (summing to 1); zero weights are kept, so
            the list always has 4 or 8 entries.
        """
        n_pitch, n_roll = self.pitch.count, self.roll.count
        rolls = self.roll.neighbours(roll) if self.roll_mode == "baked" else ((0, 1.0),)
        out = []
        for iy, wy in self.yaw.neighbours(yaw):
            for ip, wp in self.pitch.neighbours(pitch):
                base = (iy * n_pitch + ip) * n_roll
                w = wy * wp
                for ir, wr in rolls:
                    out.append((base + ir, w * wr))
        return out
