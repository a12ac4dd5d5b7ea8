"""Matplotlib plumbing of the paper's figures, and character panels drawn by the reference rasterizer.

Every figure is a `matplotlib.figure.Figure` (no pyplot, no backend switch) made under matplotlib's
defaults plus `STYLE` (its bundled DejaVu Sans font at fixed sizes), whatever the user's matplotlibrc,
and saved as PNG through Agg without a timestamp: the same numbers give the same bytes. Character panels
are `toon25d.reports.rasterize.rasterize_view` images (Pillow) placed in model coordinates.
"""
import functools
import io
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Optional, Sequence

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from toon25d.core import Model, ViewSolution
from toon25d.runtime.atomic_files import write_atomic
from .rasterize import rasterize_view
from .settings import PaperSettings

DPI = 100
MARK_COLOR = "#d62728"
KEY_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
              "#17becf", "#d62728"]
STYLE = {
    "font.family": "DejaVu Sans", "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 8,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 7, "figure.dpi": DPI,
    "savefig.dpi": DPI, "path.simplify": False, "image.interpolation": "nearest",
}


def styled(fn: Callable) -> Callable:
    """Run a figure-making function under matplotlib's defaults plus `STYLE`; the settings are restored afterwards."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context():
            matplotlib.rcdefaults()
            matplotlib.rcParams.update(STYLE)
            return fn(*args, **kwargs)

    return wrapper


def new_figure(width: float, height: float) -> Figure:
    """A constrained-layout figure, `width` x `height` inches at `DPI`."""
    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def save_figure(fig: Figure, out_dir: str | Path, name: str) -> str:
    """Save a figure as ``out_dir/name`` (PNG, no metadata timestamp), atomically; returns `name`."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    write_atomic(Path(out_dir) / name, buf.getvalue())
    return name


@dataclass(frozen=True)
class PanelSquare:
    """The square of model space a panel shows."""

    center: tuple
    half: float

    @property
    def extent(self) -> tuple[float, float, float, float]:
        cx, cy = self.center
        return (cx - self.half, cx + self.half, cy - self.half, cy + self.half)


def frame_for(shape_sets: Iterable[Sequence[np.ndarray]], margin: float = 0.07) -> PanelSquare:
    """One square that holds every shape of every view given: iterable of lists of (n, 2) arrays."""
    pts = np.concatenate([s for shapes in shape_sets for s in shapes])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = 0.5 * float((hi - lo).max()) / (1.0 - 2 * margin)
    mid = 0.5 * (lo + hi)
    return PanelSquare((float(mid[0]), float(mid[1])), max(half, 1e-9))


def draw_character(ax: Axes, model: Model, shapes: Sequence[np.ndarray], colors: np.ndarray, depths: np.ndarray,
                   frame: PanelSquare, settings: PaperSettings, title: Optional[str] = None) -> None:
    """Rasterize one view of a model into a matplotlib axes, in model coordinates."""
    px = settings.panel
    image = rasterize_view([p.triangles for p in model.parts], shapes, colors, depths, size=px,
                           center=frame.center, scale=px / (2 * frame.half), supersample=settings.supersample)
    ax.imshow(np.asarray(image), extent=frame.extent, interpolation="nearest")
    ax.set_xlim(frame.extent[0], frame.extent[1])
    ax.set_ylim(frame.extent[2], frame.extent[3])
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)


def outline(ax: Axes, vertices: np.ndarray, triangles: np.ndarray, **style: object) -> None:
    """Draw the boundary edges of a triangle mesh."""
    edges = Counter()
    for t in triangles:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edges[(min(a, b), max(a, b))] += 1
    for (a, b), n in sorted(edges.items()):
        if n == 1:
            ax.plot(vertices[[a, b], 0], vertices[[a, b], 1], **style)


def solution_view(sol: ViewSolution, n: int) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """View `n` of a solver answer: (shapes, colors, depths), as `draw_character` takes them."""
    return [s[n] for s in sol.shapes], sol.colors[n], sol.depths[n]
