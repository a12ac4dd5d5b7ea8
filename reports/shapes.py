"""Section 3: shapes between key views, linear vertex blending against ARAP (eq. 5).

Over the in-between views of every sample with two key views (a yaw x pitch grid, roll sweeps where key
views have a roll, the halfway view of every pair of key views; key views left out) we measure the area
ratio of every triangle, blended area / area in the rest drawing: its minimum and mean, and how many
triangles flip (ratio <= 0), for linear blending and for ARAP, next to the key drawings' own range. The
figure shows each sample where linear blending shrinks a triangle most.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import matplotlib as mpl
import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.colors import Normalize

from toon25d.core import Model, ModelSolver, ViewSolution, euler_to_matrix, matrix_to_euler, triangle_signed_areas

from .figures import draw_character, frame_for, new_figure, save_figure, solution_view, styled
from .samples import Sample
from .section import Section, figure_link
from .settings import PaperSettings
from .text import view_label
from .views import grid, midpoints, not_key, views

TITLE = "3. Shapes: linear vertex blending vs ARAP, eq. (5)"
SKIPPED = "No sample has two key views; section skipped.\n"
FIGURE = "fig3-shapes.png"
FIGURE_SAMPLES = 5  # at most this many columns


@dataclass
class AreaStats:
    """Area ratios (blended / rest) of one method on one sample, over every triangle at every in-between view.

    Attributes
    ----------
    min, mean : float
    flipped : int
        Triangle-views with a ratio <= 0.
    views_with_flip : int
    view_min : (N,) array
        Smallest ratio at each view.
    view_worst_part : (N,) int array
        The part holding that smallest ratio.
    """

    min: float
    mean: float
    flipped: int
    views_with_flip: int
    view_min: np.ndarray
    view_worst_part: np.ndarray


@dataclass
class SampleShapes:
    """One sample's statistics: ``views`` x ``triangles`` ratios per method, and the key drawings' own range."""

    views: int
    triangles: int
    linear: AreaStats
    arap: AreaStats
    keys_min: float
    keys_max: float


@dataclass
class FigureColumn:
    """A sample as the figure shows it: both methods at its view where linear blending shrinks a triangle most.

    Attributes
    ----------
    sample : Sample
    what : str
        What the view is (``grid``, ``roll sweep of K``, ``halfway A - B``).
    angles : (3,) yaw, pitch, roll
    linear, arap : toon25d.core.ViewSolution
        Both methods' answers at that one view.
    worst_part : int
        The part holding linear blending's smallest ratio there.
    ratio_min : dict
        ``linear`` / ``arap`` -> that part's smallest area ratio there; `flipped` the same for flips.
    flipped : dict
    """

    sample: Sample
    what: str
    angles: tuple
    linear: ViewSolution
    arap: ViewSolution
    worst_part: int
    ratio_min: dict
    flipped: dict


@dataclass
class ShapeNumbers:
    """What section 3 measures.

    Attributes
    ----------
    samples : list of Sample
        Every sample with two key views, in name order.
    stats : dict
        Sample name -> SampleShapes.
    columns : list of FigureColumn
        The samples where linear blending shrinks a triangle beyond anything the key drawings have, worst
        first (at most `FIGURE_SAMPLES`; the worst sample alone if there is none).
    grid_step, roll_step : float
        The settings the views were made with.
    """

    samples: list
    stats: dict
    columns: list
    grid_step: float
    roll_step: float

    @property
    def figure_samples(self) -> list[str]:
        """The names of the samples the figure shows, column by column."""
        return [c.sample.name for c in self.columns]

    @property
    def linear_worse(self) -> list[str]:
        """Samples where linear blending shrinks some triangle further than ARAP."""
        return [s.name for s in self.samples if self.stats[s.name].linear.min < self.stats[s.name].arap.min - 1e-9]

    @property
    def linear_flips(self) -> int:
        """Flipped triangle-views of linear blending over every sample."""
        return sum(st.linear.flipped for st in self.stats.values())

    @property
    def arap_flips(self) -> int:
        """Flipped triangle-views of ARAP over every sample."""
        return sum(st.arap.flipped for st in self.stats.values())


def area_ratios(local_shapes: Sequence[np.ndarray], rest_shapes: Sequence[np.ndarray], model: Model) -> np.ndarray:
    """Per view, the area ratio blended / rest of every triangle of every part: (N, F_total)."""
    out = []
    for i, part in enumerate(model.parts):
        rest = triangle_signed_areas(rest_shapes[i], part.triangles)
        out.append(triangle_signed_areas(local_shapes[i], part.triangles) / rest[None])
    return np.concatenate(out, axis=1)


def stats_views(model: Model, settings: PaperSettings) -> tuple[np.ndarray, list[str]]:
    """The in-between views of the distortion statistics.

    Returns
    -------
    R : (N, 3, 3) array
    labels : list of N str
        What each view is ("grid", "roll sweep of K", "halfway A - B").
    """
    angles, _, _ = grid(settings.grid_step)
    R, labels = [views(angles)], ["grid"] * len(angles)
    keys = model.key_views
    if any(abs(k.roll) > 1e-9 for k in keys):
        rolls = np.arange(0.0, 360.0, settings.roll_step * 2)
        for k in keys:
            R.append(euler_to_matrix(k.yaw, k.pitch, rolls))
            labels += [f"roll sweep of {k.name}"] * len(rolls)
    for (j, k), m in midpoints(model):
        R.append(m[None])
        labels.append(f"halfway {keys[j].name} - {keys[k].name}")
    R = np.concatenate(R)
    keep = not_key(model, R)
    return R[keep], [lab for lab, k in zip(labels, keep) if k]


def sample_stats(sample: Sample, linear_solver: ModelSolver, R: np.ndarray) -> SampleShapes:
    """Area ratios of linear blending and ARAP at the views `R` (see `SampleShapes`)."""
    model = sample.model
    bounds = np.cumsum([len(p.triangles) for p in model.parts])
    out = {}
    for key, solver in (("linear", linear_solver), ("arap", sample.solver)):
        ratios = area_ratios(solver.evaluate(R).local_shapes, sample.solver.rest_shapes, model)
        flipped = ratios <= 0
        out[key] = AreaStats(float(ratios.min()), float(ratios.mean()), int(flipped.sum()),
                             int(flipped.any(axis=1).sum()), ratios.min(axis=1),
                             np.searchsorted(bounds, ratios.argmin(axis=1), side="right"))
    key_local = [np.stack([b.key_shapes[j] for j in range(len(model.key_views))])
                 for b in sample.solver.poses[0].blends]
    kr = area_ratios(key_local, sample.solver.rest_shapes, model)
    return SampleShapes(len(R), int(sum(len(p.triangles) for p in model.parts)), out["linear"], out["arap"],
                        float(kr.min()), float(kr.max()))


def usable_samples(samples: Sequence[Sample]) -> list[Sample]:
    """The samples this section measures: those with two key views."""
    return [s for s in samples if len(s.model.key_views) >= 2]


def numbers(samples: Sequence[Sample], settings: PaperSettings) -> ShapeNumbers:
    """Every usable sample's area ratios, and the figure's columns (`samples` from `usable_samples`)."""
    measured = {}
    for s in samples:
        R, labels = stats_views(s.model, settings)
        linear = s.solver_with(shapes="linear")
        measured[s.name] = (R, labels, linear, sample_stats(s, linear, R))
    stats = {name: m[3] for name, m in measured.items()}
    shown = sorted((s for s in samples if stats[s.name].linear.min < stats[s.name].keys_min - 1e-6),
                   key=lambda s: (stats[s.name].linear.min, s.name))[:FIGURE_SAMPLES]
    if not shown:
        shown = [min(samples, key=lambda s: (stats[s.name].linear.min, s.name))]
    columns = []
    for sample in shown:
        R, labels, linear, st = measured[sample.name]
        v = int(np.argmin(st.linear.view_min))
        R_fig = R[v:v + 1]
        sols = {"linear": linear.evaluate(R_fig), "arap": sample.solver.evaluate(R_fig)}
        worst_part = int(st.linear.view_worst_part[v])
        part, rest = sample.model.parts[worst_part], sample.solver.rest_shapes[worst_part]
        ratios = {key: triangle_signed_areas(sol.local_shapes[worst_part][0], part.triangles)
                  / triangle_signed_areas(rest, part.triangles) for key, sol in sols.items()}
        columns.append(FigureColumn(sample, labels[v], tuple(matrix_to_euler(R_fig[0])), sols["linear"], sols["arap"],
                                    worst_part, {k: float(r.min()) for k, r in ratios.items()},
                                    {k: int((r <= 0).sum()) for k, r in ratios.items()}))
    return ShapeNumbers(samples, stats, columns, settings.grid_step, settings.roll_step)


def _ratio_panel(ax, part, shape, rest, frame, title, norm, cmap):
    """One part's triangles colored by log2 of their area ratio (flipped ones black)."""
    r = triangle_signed_areas(shape, part.triangles) / triangle_signed_areas(rest, part.triangles)
    colors = cmap(norm(np.log2(np.clip(r, 1e-6, None))))
    colors[r <= 0] = (0.0, 0.0, 0.0, 1.0)
    ax.add_collection(PolyCollection(shape[part.triangles], facecolors=colors, edgecolors=(0.2, 0.2, 0.2, 0.5),
                                     linewidths=0.3))
    ax.set_xlim(frame.extent[0], frame.extent[1])
    ax.set_ylim(frame.extent[2], frame.extent[3])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title)


@styled
def figure(n: ShapeNumbers, settings: PaperSettings, out_dir: str | Path) -> str:
    """Per column: both methods at the view, the worst part's triangles colored by area ratio. Returns the file name."""
    norm = Normalize(-2.0, 2.0)
    cmap = mpl.colormaps["RdBu_r"]
    cols = len(n.columns)
    fig = new_figure(2.5 * cols + 0.9, 10.4)
    axes = fig.subplots(4, cols, squeeze=False)
    for c, col in enumerate(n.columns):
        model = col.sample.model
        rest = col.sample.solver.rest_shapes
        frame = frame_for([[s[0] for s in sol.shapes] for sol in (col.linear, col.arap)])
        # Zoom on the part holding linear blending's worst triangle.
        w = col.worst_part
        part = model.parts[w]
        zoom = frame_for([[col.linear.shapes[w][0]], [col.arap.shapes[w][0]]], margin=0.1)
        for r, (key, sol, label) in enumerate((("linear", col.linear, "linear"), ("arap", col.arap, "ARAP, ours"))):
            shapes, colors, depths = solution_view(sol, 0)
            draw_character(axes[2 * r, c], model, shapes, colors, depths, frame, settings,
                           title=f"{model.name}, {label}\n{col.what}\n{view_label(*col.angles)}")
            _ratio_panel(axes[2 * r + 1, c], part, shapes[w], rest[w], zoom,
                         f"{label}, {part.name}:\nmin ratio {col.ratio_min[key]:.3f}, {col.flipped[key]} flipped",
                         norm, cmap)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, ax=axes[:, -1].tolist(), shrink=0.5, label="log2(area / rest area); black: flipped")
    cb.set_ticks([-2, -1, 0, 1, 2])
    fig.suptitle("Each sample at the in-between view where linear blending shrinks a triangle most; rows 2 and 4 "
                 "zoom on that triangle's part", fontsize=9)
    return save_figure(fig, out_dir, FIGURE)


def prose(n: ShapeNumbers) -> str:
    """The section's Markdown: the paper's claim, the area-ratio table, and what matches."""
    lines = [
        "> **Paper (section 5.1.2):** Rivers et al. \"interpolate the key shapes ... by using a linear vertex "
        "interpolation. However, their method cannot prevent local distortions in the intermediate shapes because "
        "the intermediate shapes do not consider the rotational and stretching components. In contrast, our "
        "interface enables users to input (and edit) triangulated models, so it is possible to minimize the "
        "distortion of the intermediate shapes.\"",
        "",
        figure_link(FIGURE),
        "",
        "Area ratio = a triangle's blended area / its area in the rest (base view) drawing, over every triangle of "
        f"every part at the in-between views: the yaw x pitch grid at a {n.grid_step:g} degree step, roll "
        f"sweeps at a {2 * n.roll_step:g} degree step where key views have a roll, and the halfway view of "
        "every pair of key views, key views left out. A flipped triangle has a ratio <= 0; the key drawings' own "
        "range is given for reference (their ratios are what the artist drew).",
        "",
        "| sample | views x triangles | linear: min / mean area ratio | linear: flipped (views with a flip) | "
        "ARAP: min / mean | ARAP: flipped (views) | key drawings: min / max |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in n.samples:
        st = n.stats[s.name]
        lin, ar = st.linear, st.arap
        lines.append(f"| `{s.name}` | {st.views} x {st.triangles} | {lin.min:.3f} / {lin.mean:.3f} | "
                     f"{lin.flipped} ({lin.views_with_flip}) | {ar.min:.3f} / {ar.mean:.3f} | "
                     f"{ar.flipped} ({ar.views_with_flip}) | {st.keys_min:.3f} / {st.keys_max:.3f} |")
    worse = n.linear_worse
    lines += [
        "",
        f"- Linear blending shrinks some triangle further than ARAP in {len(worse)} of {len(n.samples)} samples; "
        f"it flips {n.linear_flips} triangle-views in all, ARAP {n.arap_flips}. "
        + ("*Matches the paper* where the key shapes turn between key views: linear blending cuts the corner of "
           "the rotation and shrinks the triangles; ARAP blends the angle and the stretch separately."
           if worse else "*Does not show the paper's effect on these samples:* no key shape turns enough between "
           "key views for linear blending to shrink triangles more than ARAP."),
        "- Both methods here start from the roll-compensated key shapes (our departure, below); without it linear "
        "blending of roll-only key views collapses (see the roll compensation figure).",
    ]
    return "\n".join(lines) + "\n"


def section(samples: Sequence[Sample], settings: PaperSettings, out_dir: str | Path) -> Section:
    """Section 3 of the report (skipped when no sample has two key views)."""
    usable = usable_samples(samples)
    if not usable:
        return Section(TITLE, SKIPPED)
    n = numbers(usable, settings)
    return Section(TITLE, prose(n), n, [figure(n, settings, out_dir)])
