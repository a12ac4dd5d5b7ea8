"""view_grid: the baked grid of view rotations.

Axes: yaw over [-180, 180) (wraps), pitch over [-90, 90], and roll over
[-180, 180) (wraps) when rolls are baked, else roll held at 0. Cell index
``k = (i_yaw * n_pitch + i_pitch) * n_roll + i_roll``; the rotation of a cell is
``euler_to_matrix(yaw, pitch, roll)``.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from toon25d.core import Model, euler_to_matrix, matrix_to_euler
from toon25d.file_format.grid_axis import ArrayAxis

ROLL_CHOICES = ("auto", "on", "off")
# The finest grid step (degrees). Cells grow as 1/step^2 (1/step^3 with roll), and so do the
# bake's memory and the file: at 1 degree a pose has 65,160 cells, whose float32 remainder
# alone is half a gigabyte for the 3,438-vertex parade sample (`bake_limits`); with roll
# 23,457,600 cells, past what glTF's float32 keyframe times count (2^24).
MIN_STEP = 1.0


def _cells(step, roll):
    n = int(round(360.0 / step))
    return n * (int(round(180.0 / step)) + 1) * (n if roll else 1)


class GridOptionError(ValueError):
    """A grid option out of range: ``view_grid: <reason>``, with `reason` alone for a command's own message."""

    def __init__(self, reason: str):
        super().__init__(f"view_grid: {reason}")
        self.reason = reason


@dataclass(frozen=True)
class GridOptions:
    """How to lay out the view grid.

    Attributes
    ----------
    step : float
        Degrees between cells on every axis, from `MIN_STEP` (1) to 90; must
        divide 180 (10: the paper's limited-style camera).
    roll : {"auto", "on", "off"}
        "on" bakes a roll axis, "off" holds roll at 0 (the runtime rotates the
        character in-plane), "auto" bakes it when any key view has a nonzero roll.
    extra_yaw, extra_pitch : tuple of float
        Extra grid nodes (degrees) between the coarse ones, for smooth mode
        where a part changes faster than `step` can follow; `grid_refine`
        chooses them automatically. Limited mode never snaps to them.
    """

    step: float = 10.0
    roll: str = "auto"
    extra_yaw: tuple = ()
    extra_pitch: tuple = ()

    def __post_init__(self):
        if self.roll not in ROLL_CHOICES:
            raise GridOptionError(f"roll must be one of {', '.join(ROLL_CHOICES)}, got {self.roll!r}")
        step = self.step
        if isinstance(step, bool) or not isinstance(step, (int, float)) or not np.isfinite(step):
            raise GridOptionError(f"step must be a number of degrees, got {step!r}")
        if 0 < step < MIN_STEP:
            raise GridOptionError(f"step must be at least {MIN_STEP:g} degree, got {step:g}: the grid would have "
                             f"over {_cells(MIN_STEP, False):,} cells a pose ({_cells(MIN_STEP, True):,} with a roll axis)")
        if not 0 < step <= 90:
            raise GridOptionError(f"step must be over 0 and at most 90 degrees, got {step:g}")
        count = 180.0 / step
        if abs(count - round(count)) > 1e-9 * count:
            raise GridOptionError(f"step must divide 180 degrees evenly (e.g. 5, 10, 15, 30), got {step:g}")
        for name, lo, hi in (("extra_yaw", -180.0, 180.0), ("extra_pitch", -90.0, 90.0)):
            for a in getattr(self, name):
                if isinstance(a, bool) or not isinstance(a, (int, float)) or not lo < a < hi:
                    raise GridOptionError(f"{name} angles must be numbers strictly between {lo:g} and {hi:g}, got {a!r}")


@dataclass(frozen=True)
class ViewGrid:
    """The grid's axes; cell order yaw, pitch, roll (roll fastest)."""

    yaw: ArrayAxis
    pitch: ArrayAxis
    roll: ArrayAxis
    roll_mode: str  # "baked" or "inPlane"

    @property
    def axes(self) -> tuple[ArrayAxis, ArrayAxis, ArrayAxis]:
        """(yaw, pitch, roll), in cell order."""
        return (self.yaw, self.pitch, self.roll)

    @property
    def count(self) -> int:
        """Cells in the grid (one pose's)."""
        return self.yaw.count * self.pitch.count * self.roll.count

    def index(self, i_yaw: ArrayLike, i_pitch: ArrayLike, i_roll: ArrayLike = 0) -> np.ndarray:
        """The cell index of nodes on each axis (arrays broadcast together; yaw major, roll fastest)."""
        return (np.asarray(i_yaw) * self.pitch.count + np.asarray(i_pitch)) * self.roll.count + np.asarray(i_roll)

    def angles(self) -> np.ndarray:
        """(count, 3) array of every cell's (yaw, pitch, roll), in cell order."""
        Y, P, R = np.meshgrid(self.yaw.values, self.pitch.values, self.roll.values, indexing="ij")
        return np.column_stack([Y.ravel(), P.ravel(), R.ravel()])

    def rotations(self) -> np.ndarray:
        """(count, 3, 3) array of every cell's view rotation, in cell order."""
        a = self.angles()
        return euler_to_matrix(a[:, 0], a[:, 1], a[:, 2])

    def nearest_cell(self, R: np.ndarray) -> np.ndarray:
        """Limited mode: the cell nearest a view rotation (3x3 or (N, 3, 3)); roll ignored in inPlane mode."""
        yaw, pitch, roll = matrix_to_euler(R)
        i_roll = self.roll.nearest(roll) if self.roll_mode == "baked" else 0
        return self.index(self.yaw.nearest(yaw), self.pitch.nearest(pitch), i_roll)


def key_views_roll(model: Model) -> bool:
    """Whether any key view of any pose has a nonzero roll (beyond printed-digit noise)."""
    return any(abs(v.roll) > 1e-6 for pose in model.poses for v in pose.views)


def view_grid(model: Model, options: Optional[GridOptions] = None) -> ViewGrid:
    """The grid for a model.

    Parameters
    ----------
    model : toon25d.core.Model
    options : GridOptions, optional

    Returns
    -------
    grid : ViewGrid
    """
    options = GridOptions() if options is None else options
    step = float(options.step)
    n_yaw = int(round(360.0 / step))
    n_pitch = int(round(180.0 / step)) + 1
    baked = options.roll == "on" or (options.roll == "auto" and key_views_roll(model))
    yaw = ArrayAxis("yaw", -180.0, step, n_yaw, True).refined(options.extra_yaw)
    pitch = ArrayAxis("pitch", -90.0, step, n_pitch, False).refined(options.extra_pitch)
    roll = ArrayAxis("roll", -180.0, step, n_yaw, True) if baked else ArrayAxis("roll", 0.0, step, 1, False)
    return ViewGrid(yaw=yaw, pitch=pitch, roll=roll, roll_mode="baked" if baked else "inPlane")
