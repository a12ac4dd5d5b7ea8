"""Section 2a: anchors at the key views, 3D anchors without distortion against ours (eq. 4).

A part's anchor is the least-squares 3D point of its key-view anchors (eq. 1) projected into the view; ours
adds the view-dependent distortion (eq. 4), which brings every key view's anchors back exactly where they
were drawn. On the anchor sample (the mouse: round ears, drawn where no 3D point would put them) we measure
both methods' distance from the drawn anchors at every key view, marking the ears.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .figures import MARK_COLOR, draw_character, frame_for, new_figure, outline, save_figure, solution_view, styled
from .samples import Sample, height, marked_parts, undistorted_parts
from .section import Section, figure_link
from .settings import PaperSettings
from .text import pct, view_label

TITLE = "2a. Anchors at the key views: 3D anchors without distortion vs ours"
SKIPPED = "No sample has key views from two directions; section skipped.\n"
METHODS = [("3d", "3D anchors, no distortion"), ("distorted", "ours, eq. (4)")]  # (solver option, label)


@dataclass
class AnchorKeyNumbers:
    """What section 2a measures.

    Attributes
    ----------
    sample : Sample
    marked : list of int
        The parts the figure marks (see `samples.marked_parts`); `why` says how they were chosen.
    why : str
    solutions : dict
        Method (``3d``, ``distorted``) -> the solver's answer at the key views.
    drawn : (K, P, 2) array
        The anchors as drawn at every key view.
    errors : dict
        Method -> (K, P) distance from the drawn anchors, model units.
    undistorted : list of int
        Parts whose distortions are under 0.1 % of the height.
    worst_3d_pct, worst_ours_pct, worst_marked_3d_pct, worst_undistorted_3d_pct : float
        Worst errors, % of the model height: 3D anchors over all parts, ours, 3D on the marked parts, 3D on
        the undistorted parts.
    """

    sample: Sample
    marked: list
    why: str
    solutions: dict
    drawn: np.ndarray
    errors: dict
    undistorted: list
    worst_3d_pct: float
    worst_ours_pct: float
    worst_marked_3d_pct: float
    worst_undistorted_3d_pct: float

    @property
    def marked_names(self) -> list[str]:
        """The names of the marked parts."""
        return [self.sample.model.parts[i].name for i in self.marked]


def figure_name(n: AnchorKeyNumbers) -> str:
    """The file name of the section's figure."""
    return f"fig2a-anchors-key-views-{n.sample.name}.png"


def numbers(sample: Sample, settings: PaperSettings) -> AnchorKeyNumbers:
    """Both methods' anchors at every key view against the drawn ones."""
    model, keys = sample.model, sample.model.key_views
    h = height(model)
    marked, why = marked_parts(model, sample.solver)
    R_keys = np.stack([k.rotation for k in keys])
    sols = {m: sample.solver_with(anchors=m).evaluate(R_keys) if m != "distorted" else sample.solver.evaluate(R_keys)
            for m, _ in METHODS}
    drawn = np.stack([k.anchors for k in keys])  # (K, P, 2)
    errors = {m: np.linalg.norm(sols[m].anchors - drawn, axis=-1) for m, _ in METHODS}  # (K, P)
    undistorted = undistorted_parts(sample.solver, h)
    return AnchorKeyNumbers(
        sample, marked, why, sols, drawn, errors, undistorted,
        worst_3d_pct=float(errors["3d"].max()) / h * 100,
        worst_ours_pct=float(errors["distorted"].max()) / h * 100,
        worst_marked_3d_pct=float(errors["3d"][:, marked].max()) / h * 100 if marked else 0.0,
        worst_undistorted_3d_pct=float(errors["3d"][:, undistorted].max()) / h * 100 if undistorted else 0.0)


@styled
def figure(n: AnchorKeyNumbers, settings: PaperSettings, out_dir: str | Path) -> str:
    """Both methods at every key view, the marked parts' drawn outline and anchors over them. Returns the file name."""
    model, keys = n.sample.model, n.sample.model.key_views
    h = height(model)
    K = len(keys)
    sols = n.solutions
    fig = new_figure(max(2.3 * K, 6.0), 5.4)
    frame = frame_for([[s[j] for s in sols[m].shapes] for m, _ in METHODS for j in range(K)] + [k.shapes for k in keys])
    axes = fig.subplots(2, K, squeeze=False)
    for r, (m, label) in enumerate(METHODS):
        for j, k in enumerate(keys):
            ax = axes[r, j]
            shapes, colors, depths = solution_view(sols[m], j)
            e = n.errors[m][j, n.marked].max() if n.marked else 0.0
            draw_character(ax, model, shapes, colors, depths, frame, settings,
                           title=f"{label}\n{k.name}: marked error {pct(100 * e / h)} %")
            for i in n.marked:
                outline(ax, k.shapes[i], model.parts[i].triangles, color=MARK_COLOR, lw=0.9, ls="--")
                ax.plot(*n.drawn[j, i], marker="s", ms=5, mfc="none", mec=MARK_COLOR, mew=1.2)
                ax.plot(*sols[m].anchors[j, i], marker="x", ms=5, color="black", mew=1.2)
    fig.suptitle(f"{model.name}: key views reproduced; red dashes: the input drawing of the marked parts, "
                 "red square: input anchor, black x: computed anchor", fontsize=8)
    return save_figure(fig, out_dir, figure_name(n))


def prose(n: AnchorKeyNumbers) -> str:
    """The section's Markdown: the paper's claim, the error table, and what matches."""
    model, keys = n.sample.model, n.sample.model.key_views
    h = height(model)
    marked_names = ", ".join(f"`{name}`" for name in n.marked_names) or "none"
    lines = [
        "> **Paper (section 5.1.1):** \"in case that the input parts (red square) do not correspond to any real 3D "
        "positions, the generated results without VDD do not match even the input and are difficult to handle the "
        "position displacements in its key views. On the other hand, by using our method, the plausible positions "
        "can still be obtained.\"",
        "",
        f"Sample `{n.sample.path.name}`: {len(model.parts)} parts, key views "
        + ", ".join(f"`{k.name}` ({view_label(k.yaw, k.pitch, k.roll)})" for k in keys)
        + f". Marked: {marked_names} ({n.why}).",
        "",
        figure_link(figure_name(n)),
        "",
        "Anchor error at the key views, ||computed anchor - input anchor v_j||, in % of the model height "
        f"({h:.4g} model units):",
        "",
        "| key view | 3D, no distortion: marked parts | 3D: all parts, worst | ours: marked parts "
        "| ours: all parts, worst |",
        "| --- | --- | --- | --- | --- |",
    ]
    every = list(range(len(model.parts)))
    for j, k in enumerate(keys):
        # Called within this iteration only, so binding `j` as a default changes nothing.
        def cell(m: str, idx: list, j: int = j) -> str:
            return pct(100 * n.errors[m][j, idx].max() / h) if len(idx) else "n/a"

        lines.append(f"| `{k.name}` | {cell('3d', n.marked)} | {cell('3d', every)} | "
                     f"{cell('distorted', n.marked)} | {cell('distorted', every)} |")
    lines += [
        "",
        f"- *Matches the paper:* without the distortions the anchors miss the input by up to {pct(n.worst_3d_pct)} % "
        f"of the height ({pct(n.worst_marked_3d_pct)} % for the marked parts); with them "
        + (f"every key view's anchors come back (worst {pct(n.worst_ours_pct)} %, rounding)." if n.worst_ours_pct < 1e-6
           else f"the anchors still miss by up to {pct(n.worst_ours_pct)} %: *this does not match the paper*."),
        "- The 3D anchor is eq. (1)'s least-squares point, so without distortion the error is spread over the key "
        "views" + (f"; the {len(n.undistorted)} parts that really sit at a 3D point (distortions under 0.1 % of the "
                   f"height) are within {pct(n.worst_undistorted_3d_pct)} % either way." if n.undistorted else "."),
    ]
    return "\n".join(lines) + "\n"


def section(sample: Optional[Sample], settings: PaperSettings, out_dir: str | Path) -> Section:
    """Section 2a of the report (skipped when no sample has key views from two directions)."""
    if sample is None:
        return Section(TITLE, SKIPPED)
    n = numbers(sample, settings)
    return Section(TITLE, prose(n), n, [figure(n, settings, out_dir)])
