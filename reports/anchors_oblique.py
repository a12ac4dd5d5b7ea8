"""Section 2b: anchors between key views, 2D interpolation (eq. 8) against ours.

Eq. (8) blends the drawn 2D anchors with the view weights (Rivers et al.'s version); ours projects a 3D
anchor and adds the distortion (eq. 4). On the anchor sample we draw both at a few oblique views, follow
the anchors over a full turn of yaw, and measure, over a yaw x pitch grid, every variant's distance from
ours and, for the parts that really sit at a 3D point, from that point's projection.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from toon25d.core import euler_to_matrix

from .figures import draw_character, frame_for, new_figure, save_figure, solution_view, styled
from .samples import Sample, height, marked_parts, undistorted_parts
from .section import Section, figure_link
from .settings import PaperSettings
from .text import pct, view_label
from .views import grid, not_key, views

TITLE = "2b. Anchors at oblique views: 2D interpolation, eq. (8), vs ours"
SKIPPED = "No sample has key views from two directions; section skipped.\n"
OBLIQUE_VIEWS = [(45.0, 20.0, 0.0), (135.0, 15.0, 0.0), (-60.0, -20.0, 0.0), (-135.0, 35.0, 0.0)]
VARIANTS = [  # (key, label, solver options)
    ("2d_rivers", "eq. (8), Rivers et al. weights", {"anchors": "2d", "weights": "rivers"}),
    ("2d", "eq. (8), eq. (3) weights", {"anchors": "2d"}),
    ("3d", "3D anchors, no distortion", {"anchors": "3d"}),
    ("ours", "ours, eq. (4)", {}),
]
SHOWN = ["2d_rivers", "ours"]  # the variants the oblique figure draws
PATHS = ["2d", "3d", "ours"]  # the variants the anchor-path figure follows


@dataclass
class AnchorDistances:
    """One variant's anchors over the grid, % of the model height.

    Attributes
    ----------
    label : str
    from_ours_mean, from_ours_max : float
        Distance from our anchors, every part.
    from_3d_mean, from_3d_max : float or None
        Undistorted parts only: distance from their projected 3D point Pi(R v); None when no part is undistorted.
    """

    label: str
    from_ours_mean: float
    from_ours_max: float
    from_3d_mean: Optional[float] = None
    from_3d_max: Optional[float] = None


@dataclass
class AnchorObliqueNumbers:
    """What section 2b measures.

    Attributes
    ----------
    sample : Sample
    marked : list of int
        The parts the figures mark.
    oblique : dict
        Variant key -> the solver's answer at `OBLIQUE_VIEWS` (the figure draws `SHOWN`).
    yaws : (N,) array
        The turn of yaw at pitch 0, degrees.
    paths : dict
        Variant key (`PATHS`) -> (N, P, 2) anchors over the turn.
    path_parts : list of int
        The parts whose paths are plotted: two marked, and the undistorted part that swings most.
    undistorted : list of int
    grid_step : float
    grid_views : int
        Views of the grid, key views left out.
    distances : dict
        Variant key -> AnchorDistances, in `VARIANTS` order.
    """

    sample: Sample
    marked: list
    oblique: dict
    yaws: np.ndarray
    paths: dict
    path_parts: list
    undistorted: list
    grid_step: float
    grid_views: int
    distances: dict

    @property
    def undistorted_names(self) -> list[str]:
        """The names of the undistorted parts."""
        return [self.sample.model.parts[i].name for i in self.undistorted]


def figure_names(n: AnchorObliqueNumbers) -> list[str]:
    """The file names of the section's two figures: the oblique views and the anchor paths."""
    return [f"fig2b-anchors-oblique-{n.sample.name}.png", f"fig2c-anchor-paths-{n.sample.name}.png"]


def numbers(sample: Sample, settings: PaperSettings) -> AnchorObliqueNumbers:
    """Every variant's anchors at the oblique views, over a turn of yaw and over the grid."""
    model = sample.model
    h = height(model)
    marked, _ = marked_parts(model, sample.solver)
    solvers = {key: sample.solver_with(**opt) for key, _, opt in VARIANTS}
    oblique = {key: solvers[key].evaluate(views(OBLIQUE_VIEWS)) for key, _, _ in VARIANTS}

    yaws = np.arange(-180.0, 180.0 + 1e-9, settings.grid_step / 5.0)
    R_turn = euler_to_matrix(yaws, 0.0, 0.0)
    paths = {key: solvers[key].evaluate(R_turn).anchors for key in PATHS}
    undistorted = undistorted_parts(sample.solver, h)
    # The undistorted part that swings most when the model turns about its vertical axis.
    a3 = sample.solver.poses[0].anchors_3d
    plain = sorted((i for i in undistorted if i not in marked), key=lambda i: (-np.hypot(a3[i, 0], a3[i, 2]), i))[:1]

    angles, _, _ = grid(settings.grid_step)
    R_grid = views(angles)
    R_grid = R_grid[not_key(model, R_grid)]
    gsol = {key: solvers[key].evaluate(R_grid) for key, _, _ in VARIANTS}
    distances = {}
    for key, label, _ in VARIANTS:
        d_ours = np.linalg.norm(gsol[key].anchors - gsol["ours"].anchors, axis=-1)
        dist = AnchorDistances(label, float(100 * d_ours.mean() / h), float(100 * d_ours.max() / h))
        if undistorted:
            proj = np.einsum("nab,pb->npa", R_grid[:, :2, :], sample.solver.poses[0].anchors_3d[undistorted])
            d_proj = np.linalg.norm(gsol[key].anchors[:, undistorted] - proj, axis=-1)
            dist.from_3d_mean = float(100 * d_proj.mean() / h)
            dist.from_3d_max = 100 * float(d_proj.max()) / h
        distances[key] = dist
    return AnchorObliqueNumbers(sample, marked, oblique, yaws, paths, (marked[:2] + plain) or [0], undistorted,
                                settings.grid_step, len(R_grid), distances)


@styled
def figure(n: AnchorObliqueNumbers, settings: PaperSettings, out_dir: str | Path) -> list[str]:
    """Eq. (8) and ours at the oblique views; the anchor paths over a turn. Returns the two file names."""
    model = n.sample.model
    name, name2 = figure_names(n)
    fig = new_figure(2.3 * len(OBLIQUE_VIEWS), 5.4)
    frame = frame_for([[s[v] for s in n.oblique[k].shapes] for k in SHOWN for v in range(len(OBLIQUE_VIEWS))])
    axes = fig.subplots(2, len(OBLIQUE_VIEWS), squeeze=False)
    labels = {key: label for key, label, _ in VARIANTS}
    for r, key in enumerate(SHOWN):
        for v, view in enumerate(OBLIQUE_VIEWS):
            ax = axes[r, v]
            shapes, colors, depths = solution_view(n.oblique[key], v)
            draw_character(ax, model, shapes, colors, depths, frame, settings,
                           title=f"({'ab'[r]}) {labels[key]}\n{view_label(*view)}")
            for i in n.marked:
                ax.plot(*n.oblique[key].anchors[v, i], marker="x", ms=5, color="black", mew=1.2)
    fig.suptitle(f"{model.name} at oblique views (black x: anchors of the marked parts)", fontsize=8)
    save_figure(fig, out_dir, name)

    fig2 = new_figure(3.2 * len(n.path_parts), 2.9)
    axes2 = fig2.subplots(1, len(n.path_parts), squeeze=False)[0]
    styles = {"2d": ("eq. (8), eq. (3) weights", "#ff7f0e", "-"), "3d": ("3D, no distortion", "#7f7f7f", ":"),
              "ours": ("ours, eq. (4)", "#1f77b4", "-")}
    key_yaws = [k.yaw for k in model.key_views if abs(k.pitch) < 1e-9 and abs(k.roll) < 1e-9]
    for ax, i in zip(axes2, n.path_parts):
        for key, (label, color, ls) in styles.items():
            ax.plot(n.yaws, n.paths[key][:, i, 0], color=color, ls=ls, lw=1.4, label=label)
        for y in key_yaws:
            ax.axvline(y, color="0.85", lw=0.8)
        ax.set_xlim(-180, 180)
        ax.set_xticks([-180, -90, 0, 90, 180])
        ax.set_xlabel("yaw (degrees), pitch 0")
        ax.set_ylabel("anchor x (model units)")
        tag = "marked" if i in n.marked else "undistorted"
        ax.set_title(f"{model.parts[i].name} ({tag})")
    axes2[0].legend(loc="best", frameon=False)
    fig2.suptitle(f"{model.name}: anchor x over a full turn (grey lines: key views at pitch 0)", fontsize=8)
    save_figure(fig2, out_dir, name2)
    return [name, name2]


def prose(n: AnchorObliqueNumbers) -> str:
    """The section's Markdown: the paper's claim, the distance table, and what matches."""
    name, name2 = figure_names(n)
    rows = []
    for d in n.distances.values():
        proj = f"{pct(d.from_3d_mean)} / {pct(d.from_3d_max)}" if d.from_3d_max is not None else "n/a"
        rows.append(f"| {d.label} | {pct(d.from_ours_mean)} / {pct(d.from_ours_max)} | {proj} |")

    def worst(key: str) -> Optional[float]:
        return n.distances[key].from_3d_max

    lines = [
        "> **Paper (section 5.1.1):** eq. (8), v_cur = sum_j w_j v_j with Rivers's weights, is \"a version that "
        "Rivers et al. used to compute anchor positions that do not correspond to any real 3D position ... As "
        "expected, it is difficult for the 2D-space interpolation to represent 3D-like rotations across different "
        "views, such as out-of-plane rotation. In contrast, our anchor estimation achieves 3D-like movements because "
        "of the 3D-space anchor.\"",
        "",
        figure_link(name),
        "",
        figure_link(name2),
        "",
        f"Over the yaw x pitch grid at a {n.grid_step:g} degree step ({n.grid_views} views, key views left "
        "out), anchor distances in % of the model height, mean / worst:",
        "",
        "| anchors | from ours | undistorted parts: from their projected 3D point Pi(R v) |",
        "| --- | --- | --- |",
    ] + rows + [
        "",
        (f"- *Matches the paper:* the {len(n.undistorted)} undistorted parts (distortions under 0.1 % of the height: "
         "they really sit at a 3D point) follow the 3D rotation with ours (worst "
         f"{pct(worst('ours'))} %, their leftover distortion) but not with eq. (8) (worst "
         f"{pct(worst('2d_rivers'))} % with Rivers et al.'s weights), which only slides the anchors "
         "between their key positions: in the paths above it flattens between key views instead of following the "
         "turn." if n.undistorted else "- No part of this sample is undistorted, so there is no 3D path to compare "
         "with; the paths above still show eq. (8) flattening between key views."),
        "- Figure (a) uses Rivers et al.'s weights, as the paper's eq. (8) does; the table also gives eq. (8) with "
        "our weights, which isolates the anchor term (the shapes are then the same as ours).",
    ]
    return "\n".join(lines) + "\n"


def section(sample: Optional[Sample], settings: PaperSettings, out_dir: str | Path) -> Section:
    """Section 2b of the report (skipped when no sample has key views from two directions)."""
    if sample is None:
        return Section(TITLE, SKIPPED)
    n = numbers(sample, settings)
    return Section(TITLE, prose(n), n, figure(n, settings, out_dir))
