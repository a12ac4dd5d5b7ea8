"""grid_axis: one axis of the view grid (file-format.md 2.2, 2.3), in scalar and in array form.

An axis is uniform (cell i at ``start + i * step``) or refined: its cells sit
at the listed ``values``, every coarse node ``start + m * step`` among them
and extra nodes between, where smooth mode needs them. Limited mode snaps to
the coarse nodes only (the limited-style camera steps by `step` either way).

The two forms hold the same rules, side by side so they cannot drift:

- `ScalarAxis`, one angle at a time in pure Python floats: a player calls it
  once a frame, where numpy's per-call overhead would dominate.
- `ArrayAxis`, many angles at once in numpy: the bake and its reports look up
  thousands of views, and write the axis into the file (`ArrayAxis.as_json`).

The shared rules: the nearest coarse node is ``floor(f + 0.5)`` with
``f = (angle - start) / step`` (ties go up, as in every runtime), wrapped on a
circle and clamped otherwise; smooth mode blends the two cells around the
angle linearly, clamping to the end cell (weight 0 on its partner) outside a
non-wrapping axis.
"""
import bisect
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

NODE_TOLERANCE = 1e-6  # degrees: how close a value must be to a coarse node to be it (the format's rule)


def coarse_nodes(start: float, step: float, count: int, wrap: bool, values: Sequence[float]) -> tuple[int, ...]:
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
class ScalarAxis:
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

    def value(self, i: int) -> float:
        """Angle of cell i, degrees."""
        if self.values is None:
            return self.start + i * self.step
        return self.values[i]

    def nearest(self, angle: float) -> int:
        """Index of the nearest coarse cell: wraps, or clamps into the axis."""
        i = math.floor((angle - self.start) / self.step + 0.5)
        if self.values is None:
            return i % self.count if self.wrap else min(max(i, 0), self.count - 1)
        n_coarse = len(self.coarse)
        return self.coarse[i % n_coarse if self.wrap else min(max(i, 0), n_coarse - 1)]

    def neighbours(self, angle: float) -> tuple[tuple[int, float], tuple[int, float]]:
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
class ArrayAxis:
    """One axis of the grid: cell i is at ``start + i * step`` degrees, or at ``nodes[i]`` on a refined axis.

    A refined axis keeps every coarse node ``start + m * step`` and has extra
    ones between them (smooth mode reads them; limited mode snaps to the
    coarse nodes only, the paper's limited-style camera).
    """

    name: str
    start: float
    step: float
    count: int
    wrap: bool
    nodes: tuple = None  # sorted node angles of a refined axis, else None

    @property
    def values(self) -> np.ndarray:
        """The cells' angles, degrees: (count,) float array."""
        if self.nodes is not None:
            return np.array(self.nodes, dtype=float)
        return self.start + self.step * np.arange(self.count)

    @property
    def coarse_count(self) -> int:
        """How many coarse nodes (``start + m * step``) the axis has."""
        if self.nodes is None:
            return self.count
        return int(round(360.0 / self.step)) if self.wrap else int(round((self.nodes[-1] - self.start) / self.step)) + 1

    def as_json(self) -> dict:
        """The axis as the extension's ``axes.<name>`` record: start, step, count, wrap (and values when refined)."""
        out = {"start": float(self.start), "step": float(self.step), "count": int(self.count), "wrap": bool(self.wrap)}
        if self.nodes is not None:
            out["values"] = [float(v) for v in self.nodes]
        return out

    def nearest(self, angle: ArrayLike) -> np.ndarray:
        """Index of the nearest coarse cell (wrapping or clamping; ties go up, as in every runtime): array-friendly."""
        m = np.floor((np.asarray(angle, dtype=float) - self.start) / self.step + 0.5).astype(np.int64)
        M = self.coarse_count
        m = np.mod(m, M) if self.wrap else np.clip(m, 0, M - 1)
        if self.nodes is None:
            return m
        coarse = np.searchsorted(self.values, self.start + self.step * np.arange(M) - 1e-9)
        return coarse[m]

    def neighbours(self, angles: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Smooth mode's two cells around each angle and the share of the second: (i0, i1, t), each (V,)."""
        angles = np.asarray(angles, dtype=float)
        if self.nodes is None:
            f = (angles - self.start) / self.step
            i0 = np.floor(f).astype(np.int64)
            t = f - i0
            i1 = i0 + 1
            if self.wrap:
                return np.mod(i0, self.count), np.mod(i1, self.count), t
        else:
            v = self.values
            if self.wrap:
                a = self.start + np.mod(angles - self.start, 360.0)
                i0 = np.clip(np.searchsorted(v, a, side="right") - 1, 0, self.count - 1)
                ends = np.append(v, self.start + 360.0)
                t = (a - v[i0]) / (ends[i0 + 1] - v[i0])
                return i0, np.mod(i0 + 1, self.count), t
            i0 = np.searchsorted(v, angles, side="right") - 1
            i1 = i0 + 1
            inside = (i0 >= 0) & (i1 <= self.count - 1)
            a0, a1 = np.clip(i0, 0, self.count - 1), np.clip(i1, 0, self.count - 1)
            t = np.where(inside, (angles - v[a0]) / np.where(inside, v[a1] - v[a0], 1.0), 0.0)
        if self.count == 1:
            return np.zeros_like(i0), np.zeros_like(i0), np.zeros_like(t)
        low, high = i0 < 0, i1 > self.count - 1
        t = np.where(low | high, 0.0, t)
        i0 = np.clip(i0, 0, self.count - 1)
        i1 = np.where(high, i0, np.clip(i1, 0, self.count - 1))
        return i0, i1, t

    def refined(self, extra: Iterable[float]) -> "ArrayAxis":
        """This axis with extra nodes (degrees) added between the coarse ones."""
        extra = [float(a) for a in extra]
        if not extra:
            return self
        nodes = np.unique(np.round(np.concatenate([self.values, extra]), 9))
        return ArrayAxis(self.name, self.start, self.step, len(nodes), self.wrap, tuple(float(v) for v in nodes))
