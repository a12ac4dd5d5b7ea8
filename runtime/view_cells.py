"""view_cells: which baked cells a view reads, and with what weights (file-format.md 2.2, 2.3).

Pure Python over floats: a frame calls this once, so it avoids numpy's
per-call overhead. `GridAxes` is the grid description from the file.

An axis is uniform (cell i at ``start + i * step``) or refined: its cells sit
at the listed ``values``, every coarse node ``start + m * step`` among them
and extra nodes between, where smooth mode needs them. Limited mode snaps to
the coarse nodes only (the limited-style camera steps by `step` either way).
"""
import bisect
import math
from dataclasses import dataclass, field

NODE_TOLERANCE = 1e-6  # degrees: how close a value must be to a coarse node to be it (the format's rule)


def coarse_nodes(start, step, count, wrap, values):
    """Check an axis's node angles against the format's rules; the index of each coarse node.

    Parameters
    ----------
    start, step : float
        Degrees; the coarse nodes are ``start + m * step``.
    count : int
        Cells on the axis.
    wrap : bool
        Whether the axis is a circle (the interval after the last value ends
        at ``start + 360``, cell 0).
    values : sequence of float
        The cells' angles, degrees.

    Returns
    -------
    coarse : tuple of int
        ``coarse[m]`` is the index i with ``values[i] == start + m * step``
        (within `NODE_TOLERANCE`).

    Raises
    ------
    ValueError
        A rule is broken; the message says which value and how.
    """
    if count < 1 or len(values) != count:
        raise ValueError(f"{len(values)} values for {count} cells (one per cell)")
    if values[0] != start:
        raise ValueError(f"values[0] is {values[0]:g}, but the axis starts at {start:g}")
    for i in range(1, count):
        if not values[i] > values[i - 1]:
            raise ValueError(f"values must increase: values[{i}] = {values[i]:g} after {values[i - 1]:g}")
    if wrap:
        if not values[-1] < start + 360.0:
            raise ValueError(f"a wrapping axis's values must stay under start + 360 = {start + 360.0:g}, "
                             f"values[{count - 1}] is {values[-1]:g}")
        n_coarse = round(360.0 / step)
        if abs(n_coarse * step - 360.0) > 1e-6:
            raise ValueError(f"a wrapping axis must cover 360 degrees, {n_coarse} coarse steps x {step:g} do not")
    else:
        span = (values[-1] - start) / step
        if not span < count:  # (strictly increasing values hold at most `count` coarse nodes; and no inf)
            raise ValueError(f"values[{count - 1}] = {values[-1]:g} is past the {count} coarse nodes of step {step:g}")
        n_coarse = round(span) + 1
        end = start + (n_coarse - 1) * step
        if abs(values[-1] - end) > NODE_TOLERANCE:
            raise ValueError(f"the last value {values[-1]:g} is not a coarse node (start + m x {step:g})")
    if n_coarse > count:  # (strictly increasing values cannot hold more coarse nodes than cells)
        raise ValueError(f"{n_coarse} coarse nodes of step {step:g} do not fit in {count} values")
    coarse = []
    for m in range(n_coarse):
        node = start + m * step
        i = bisect.bisect_left(values, node - NODE_TOLERANCE)
        if i + 1 < count and abs(values[i + 1] - node) < abs(values[i] - node):
            i += 1  # two values within the tolerance: the nearer is the node
        if i >= count or abs(values[i] - node) > NODE_TOLERANCE:
            raise ValueError(f"the coarse node {node:g} (start + {m} x {step:g}) is not one of the values")
        coarse.append(i)
    return tuple(coarse)


@dataclass(frozen=True)
class Axis:
    """One grid axis: cell i is at ``start + i * step`` degrees, or at ``values[i]`` on a refined axis.

    Attributes
    ----------
    start, step : float
        Degrees. `step` is the coarse step (limited mode, the arrow keys).
    count : int
        Cells on the axis.
    wrap : bool
        Whether the axis is a circle of 360 degrees.
    values : tuple of float or None
        The cells' angles on a refined axis (checked by `coarse_nodes`;
        ValueError if they break a rule); None on a uniform axis.
    coarse : tuple of int or None
        Index of each coarse node ``start + m * step`` (None when uniform).
    """

    start: float
    step: float
    count: int
    wrap: bool
    values: tuple = None
    coarse: tuple = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.values is not None:
            values = tuple(float(v) for v in self.values)
            object.__setattr__(self, "values", values)
            object.__setattr__(self, "coarse", coarse_nodes(self.start, self.step, self.count, self.wrap, values))

    def value(self, i):
        """Angle of cell i, degrees."""
        if self.values is None:
            return self.start + i * self.step
        return self.values[i]

    def nearest(self, angle):
        """Index of the nearest coarse cell: wraps, or clamps into the axis."""
        i = math.floor((angle - self.start) / self.step + 0.5)
        if self.values is None:
            return i % self.count if self.wrap else min(max(i, 0), self.count - 1)
        n_coarse = len(self.coarse)
        return self.coarse[i % n_coarse if self.wrap else min(max(i, 0), n_coarse - 1)]

    def neighbours(self, angle):
        """((i0, 1 - t), (i1, t)): the two cells around `angle` and their linear weights."""
        if self.values is not None:
            return self._refined_neighbours(angle)
        f = (angle - self.start) / self.step
        i0 = math.floor(f)
        t = f - i0
        if self.wrap:
            return (i0 % self.count, 1.0 - t), ((i0 + 1) % self.count, t)
        if i0 < 0:
            return (0, 1.0), (0, 0.0)
        if i0 >= self.count - 1:
            return (self.count - 1, 1.0), (self.count - 1, 0.0)
        return (i0, 1.0 - t), (i0 + 1, t)

    def _refined_neighbours(self, angle):
        values, count = self.values, self.count
        if self.wrap:
            a = self.start + (angle - self.start) % 360.0  # in [start, start + 360]: the top by rounding only
            i0 = bisect.bisect_right(values, a) - 1
            v0 = values[i0]
            v1 = values[i0 + 1] if i0 + 1 < count else self.start + 360.0  # the last interval wraps to cell 0
            t = (a - v0) / (v1 - v0)
            return (i0, 1.0 - t), ((i0 + 1) % count, t)
        if angle <= values[0]:
            return (0, 1.0), (0, 0.0)
        if angle >= values[-1]:
            return (count - 1, 1.0), (count - 1, 0.0)
        i0 = bisect.bisect_right(values, angle) - 1
        v0 = values[i0]
        t = (angle - v0) / (values[i0 + 1] - v0)
        return (i0, 1.0 - t), (i0 + 1, t)


@dataclass(frozen=True)
class GridAxes:
    """The view grid: three axes, cell order yaw, pitch, roll (roll fastest).

    Attributes
    ----------
    yaw, pitch, roll : Axis
    roll_mode : str
        "baked" (roll is a grid axis) or "inPlane" (roll 0 only; the player
        turns the whole character by the roll).
    """

    yaw: Axis
    pitch: Axis
    roll: Axis
    roll_mode: str

    @property
    def count(self):
        return self.yaw.count * self.pitch.count * self.roll.count

    def index(self, i_yaw, i_pitch, i_roll=0):
        return (i_yaw * self.pitch.count + i_pitch) * self.roll.count + i_roll

    def cell_angles(self, k):
        """(yaw, pitch, roll) of cell k, degrees."""
        i_roll = k % self.roll.count
        rest = k // self.roll.count
        return self.yaw.value(rest // self.pitch.count), self.pitch.value(rest % self.pitch.count), \
            self.roll.value(i_roll)

    def limited(self, yaw, pitch, roll):
        """Limited mode: [(k, 1.0)], the nearest cell to canonical angles."""
        i_roll = self.roll.nearest(roll) if self.roll_mode == "baked" else 0
        return [(self.index(self.yaw.nearest(yaw), self.pitch.nearest(pitch), i_roll), 1.0)]

    def smooth(self, yaw, pitch, roll):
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
