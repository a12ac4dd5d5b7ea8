"""Section 1: blending weights of key views that differ only by roll (the paper's ghost experiment).

The ghost's key views all see it from one direction, turned by 0, 90 and 180 degrees of roll. At the view
rolled by 135 degrees we measure the weights of eq. (3) (ours: phi_j = ||R - R_j||_F^alpha, normalized) and
of the three methods the paper compares against (Rivers et al., Rademacher, Koyama et al.): the weights
themselves, how many different weight rows each method gives over a full turn of roll, and how far each is
from every key drawing at its own key view. The paper prints (0.0145, 0.4928, 0.4928) for ours.
"""
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from toon25d.core import ViewSolution, euler_to_matrix

from .figures import KEY_COLORS, draw_character, frame_for, new_figure, save_figure, solution_view, styled
from .samples import Sample, height
from .section import Section, figure_link
from .settings import PaperSettings
from .text import fmt_w, fmt_w4, pct, round_half_up

TITLE = "1. Weight computation: key views that differ only by roll"
SKIPPED = "No sample has key views that differ only by roll; section skipped.\n"
FIGURE = "fig1-weights-ghost.png"

# What the paper prints, quoted as its claim (never our result).
PAPER_GHOST_WEIGHTS = ("0.0145", "0.4928", "0.4928")
WEIGHT_METHODS = [  # (solver option, label)
    ("rivers", "Rivers et al."), ("rademacher", "Rademacher"), ("koyama", "Koyama et al."),
    ("frobenius", "ours, eq. (3)")]
GHOST_ROLL = 135.0


@dataclass
class MethodWeights:
    """One weighting method on the roll-only key views.

    Attributes
    ----------
    label : str
    weights : (K,) array
        At the rolled view (`GHOST_ROLL`).
    key_error_pct : list of K float
        Worst vertex error at each key view, % of the model height.
    distinct_rows : int
        Different weight rows (to 9 places) over a full turn of roll.
    curve : (N, K) array
        The weights over the roll sweep.
    solution : toon25d.core.ViewSolution
        The solver's answer at the rolled view (the figure draws it).
    """

    label: str
    weights: np.ndarray
    key_error_pct: list
    distinct_rows: int
    curve: np.ndarray
    solution: ViewSolution


@dataclass
class WeightNumbers:
    """What section 1 measures.

    Attributes
    ----------
    sample : Sample
    roll : float
        The rolled view's roll, degrees.
    sweep : (N,) array
        Rolls of the sweep, 0 to 360 degrees inclusive.
    methods : dict
        Solver option (``rivers``, ``rademacher``, ``koyama``, ``frobenius``) -> MethodWeights, in that order.
    closed_form : (K,) array
        Eq. (3) written out for roll-only key views: phi_j = (2 sqrt(1 - cos(roll - roll_j)))^alpha.
    key_depths : (K, P) array
        Our depths at the key views (the figure draws the key drawings with them).
    """

    sample: Sample
    roll: float
    sweep: np.ndarray
    methods: dict
    closed_form: np.ndarray
    key_depths: np.ndarray

    @property
    def ours(self) -> np.ndarray:
        """Eq. (3)'s weights at the rolled view."""
        return self.methods["frobenius"].weights

    @property
    def ours_rounded(self) -> tuple[Decimal, ...]:
        """Ours rounded half up to the paper's four places (Decimals)."""
        return tuple(round_half_up(x, 4) for x in self.ours)

    @property
    def paper_rest(self) -> Decimal:
        """(1 - the paper's first weight) / 2: how the paper's other two weights follow from its rounded first."""
        return (Decimal(1) - Decimal(PAPER_GHOST_WEIGHTS[0])) / 2

    @property
    def turn_views(self) -> int:
        """Views of the sweep in one turn (360 itself left out)."""
        return int((self.sweep < 360.0).sum())


def closed_form_roll_weights(key_rolls: Sequence[float] | np.ndarray, roll: float, alpha: float) -> np.ndarray:
    """Eq. (3) for key views that differ only by roll: ||Rz(a) - Rz(b)||_F = 2 sqrt(1 - cos(a - b))."""
    d = 2.0 * np.sqrt(1.0 - np.cos(np.radians(np.asarray(key_rolls) - roll)))
    phi = d ** alpha
    return phi / phi.sum()


def numbers(ghost: Sample, settings: PaperSettings) -> WeightNumbers:
    """Every method's weights at roll `GHOST_ROLL` and over a full turn of roll, and its error at the key views."""
    model = ghost.model
    keys = model.key_views
    K = len(keys)
    h = height(model)
    key_rolls = np.array([k.roll for k in keys])
    base = keys[0]
    R_roll = euler_to_matrix(base.yaw, base.pitch, GHOST_ROLL)
    sweep = np.arange(0.0, 360.0 + 1e-9, settings.roll_step)
    R_sweep = euler_to_matrix(base.yaw, base.pitch, sweep)
    R_keys = np.stack([k.rotation for k in keys])
    methods = {}
    for option, label in WEIGHT_METHODS:
        solver = ghost.solver_with(weights=option) if option != "frobenius" else ghost.solver
        at = solver.evaluate(R_roll)
        curve = solver.evaluate(R_sweep).weights
        at_keys = solver.evaluate(R_keys)
        err = [max(float(np.abs(at_keys.shapes[i][j] - keys[j].shapes[i]).max()) for i in range(len(model.parts)))
               for j in range(K)]
        methods[option] = MethodWeights(
            label, at.weights[0].copy(), [100.0 * e / h for e in err],
            int(len(np.unique(np.round(curve[sweep < 360.0], 9), axis=0))), curve, at)
    return WeightNumbers(ghost, GHOST_ROLL, sweep, methods,
                         closed_form_roll_weights(key_rolls, GHOST_ROLL, model.alpha),
                         ghost.solver.evaluate(R_keys).depths)


@styled
def figure(n: WeightNumbers, settings: PaperSettings, out_dir: str | Path) -> str:
    """The key views; the four methods at the rolled view; their weights over the roll. Returns the file name."""
    model = n.sample.model
    keys = model.key_views
    K = len(keys)
    base = keys[0]
    fig = new_figure(10.0, 8.6)
    gs = fig.add_gridspec(3, 4, height_ratios=[1.0, 1.12, 0.9])
    shapes_all = [k.shapes for k in keys] + [[s[0] for s in r.solution.shapes] for r in n.methods.values()]
    frame = frame_for(shapes_all)
    for j, k in enumerate(keys[:3]):
        ax = fig.add_subplot(gs[0, j])
        draw_character(ax, model, k.shapes, k.colors, n.key_depths[j], frame, settings,
                       title=f"key view {k.name}\n(roll {k.roll:.0f}, input)")
    ax = fig.add_subplot(gs[0, 3])
    ax.axis("off")
    ax.text(0.0, 0.5, f"{model.name}: {K} key views that\nsee it from the same\ndirection "
            f"(yaw {base.yaw:.0f}, pitch {base.pitch:.0f});\nbelow: every method at\nroll {n.roll:.0f}, "
            "and the weights\nover a full turn of roll", va="center", ha="left", transform=ax.transAxes)
    for c, (option, label) in enumerate(WEIGHT_METHODS):
        r = n.methods[option]
        ax = fig.add_subplot(gs[1, c])
        shapes, colors, depths = solution_view(r.solution, 0)
        draw_character(ax, model, shapes, colors, depths, frame, settings,
                       title=f"({'abcd'[c]}) {label}\nw = {fmt_w4(r.weights)}")
    for c, (option, label) in enumerate(WEIGHT_METHODS):
        r = n.methods[option]
        ax = fig.add_subplot(gs[2, c])
        for j, k in enumerate(keys):
            # Dashes of their own, so that curves lying on each other stay visible.
            ax.plot(n.sweep, r.curve[:, j], color=KEY_COLORS[j % len(KEY_COLORS)], lw=1.4, label=k.name,
                    ls=("-", (0, (5, 3)), (0, (1, 2)))[j % 3])
        ax.axvline(n.roll, color="0.4", lw=0.8, ls="--")
        for k in keys:
            ax.axvline(k.roll % 360, color="0.8", lw=0.6)
        ax.set_xlim(0, 360)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xticks([0, 90, 180, 270, 360])
        ax.set_xlabel("camera roll (degrees)")
        if c == 0:
            ax.set_ylabel("weight")
            ax.legend(loc="upper right", frameon=False)
        ax.set_title(label)
    fig.suptitle(f"Weights at a view rolled by {n.roll:.0f} degrees ({model.name} sample)")
    return save_figure(fig, out_dir, FIGURE)


def prose(n: WeightNumbers) -> str:
    """The section's Markdown: the paper's claim, the table of methods, and what matches."""
    model = n.sample.model
    keys = model.key_views
    K = len(keys)
    base = keys[0]
    ours = n.ours
    lines = [
        "> **Paper (section 5.2, weight-comparison figure):** the key views are \"the front view (regular attitude) "
        "and two attitudes rotated at 90 and 180 degrees around the Z-axis ... Rivers's system constructs a "
        "Delaunay triangulation of key viewpoints in a 2D parameterization of the angle space (i.e., yaw and pitch) "
        "... Rademacher's method directly constructs a convex hull of the key viewpoints in 3D space. Therefore, "
        "in the case of the above key viewpoints which have the same yaw and pitch angles and positions, these "
        "methods cannot compute the blending weights at all. Koyama's method relies only on an angle between the "
        "viewing ray and key viewpoint position, so their system equally blends all of the above data and shows an "
        "inappropriate rotation result. ... by using our blending method, plausible results can still be obtained.\" "
        f"The figure prints our method's weights at roll {n.roll:.0f} as "
        f"({', '.join(PAPER_GHOST_WEIGHTS)}).",
        "",
        f"Sample `{n.sample.path.name}`: {len(model.parts)} parts, key views "
        + ", ".join(f"`{k.name}` (roll {k.roll:.0f})" for k in keys)
        + f", all seen from yaw {base.yaw:.0f}, pitch {base.pitch:.0f}; the view is roll {n.roll:.0f}, "
        f"alpha = {model.alpha:g}.",
        "",
        figure_link(FIGURE),
        "",
        f"| method | weights at roll {n.roll:.0f} ({', '.join(k.name for k in keys)}) | different weight rows over "
        f"a full turn of roll ({n.turn_views} views) | worst vertex error at the key views "
        f"({', '.join(k.name for k in keys)}), % of model height |",
        "| --- | --- | --- | --- |",
    ]
    for option, label in WEIGHT_METHODS:
        r = n.methods[option]
        lines.append(f"| {label} | {fmt_w(r.weights)} | {r.distinct_rows} | "
                     + ", ".join(pct(e) for e in r.key_error_pct) + " |")
    lines.append(f"| paper, eq. (3) | ({', '.join(PAPER_GHOST_WEIGHTS)}) | | |")
    lines += [
        "",
        f"**Ours, eq. (3), at roll {n.roll:.0f}: w = {fmt_w(ours)}** "
        "(closed form for roll-only key views, phi_j = (2 sqrt(1 - cos(roll - roll_j)))^alpha: "
        f"{fmt_w(n.closed_form)}).",
        "",
        f"- *Matches the paper, up to its rounding.* Rounded to four places our first weight is {n.ours_rounded[0]}, "
        f"the paper's. The other two are {n.ours_rounded[1]}, not {PAPER_GHOST_WEIGHTS[1]}: the paper's "
        f"{PAPER_GHOST_WEIGHTS[1]} is (1 - {PAPER_GHOST_WEIGHTS[0]}) / 2 = {n.paper_rest.normalize()}, rounded half "
        f"up, computed from its already rounded first weight, while (1 - {ours[0]:.6f}) / 2 = "
        f"{(1 - ours[0]) / 2:.6f}.",
    ]
    rv, rd, ko, fr = n.methods["rivers"], n.methods["rademacher"], n.methods["koyama"], n.methods["frobenius"]
    lines.append(
        "- *Rivers et al. and Rademacher cannot tell these key views apart:* their weights "
        + ("are the same at every roll" if rv.distinct_rows == 1 and rd.distinct_rows == 1
           else "change with roll only through the fallbacks")
        + f" ({rv.distinct_rows} and {rd.distinct_rows} different weight rows over the turn). "
        "The paper says they \"cannot compute the blending weights at all\": the three key views are one point of "
        "their yaw/pitch plane (one camera direction), so there is no triangle to be inside. Our implementations "
        "give all the weight to the first of the coincident key views instead of failing, so (a) and (b) draw the "
        f"`{keys[0].name}` drawing turned by the roll, and miss the other key drawings by up to "
        f"{pct(max(rv.key_error_pct))} % of the model height at their own key views.")
    ko_hit = sum(e < 1e-6 for e in ko.key_error_pct)
    lines.append(
        f"- *Koyama et al. blends them equally:* {fmt_w(ko.weights)} at roll {n.roll:.0f} and at every "
        f"other roll ({ko.distinct_rows} weight row{'s' if ko.distinct_rows != 1 else ''}), so it reproduces "
        + ("none" if ko_hit == 0 else f"only {ko_hit}") + f" of the {K} key views (its smallest error there is "
        f"{pct(min(ko.key_error_pct))} %, its largest {pct(max(ko.key_error_pct))} % of the height), as the "
        "paper says.")
    lines.append(
        f"- *Eq. (3) separates them:* the weights follow the roll ({fr.distinct_rows} "
        f"different rows), and " + ("every key view comes back" if max(fr.key_error_pct) < 1e-6
                                    else "yet *not every key view comes back*")
        + f" (worst error {pct(max(fr.key_error_pct))} % of the height).")
    lines.append(
        "- Unlike the paper's figure, (a) to (c) here are turned by the current roll: our roll compensation "
        "(see the departures below) rotates every blended shape by the view's roll, whatever the weights.")
    return "\n".join(lines) + "\n"


def section(ghost: Optional[Sample], settings: PaperSettings, out_dir: str | Path) -> Section:
    """Section 1 of the report (skipped when no sample has roll-only key views)."""
    if ghost is None:
        return Section(TITLE, SKIPPED)
    n = numbers(ghost, settings)
    return Section(TITLE, prose(n), n, [figure(n, settings, out_dir)])
