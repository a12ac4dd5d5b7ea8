"""How we handle the camera's roll, measured: three paragraphs of the departures section.

- Roll compensation: each key shape is turned back by its key view's roll before the blend, and the blend
  turned by the current roll. Over a full turn of roll of the roll-only key views (the ghost) we measure the
  smallest area ratio and the flipped triangles of linear blending of the drawings as drawn, of linear
  blending after roll compensation, and of ours (ARAP after roll compensation); the figure shows two rolls.
- Near the poles: the turn is the Euler roll, which is arbitrary at pitch +-90; we measure how far two
  views a fraction of a degree apart there are in weights, anchors and shapes.
- In-plane roll in the baked files: a file without a roll axis plays the roll as a turn of the roll-0
  drawing; we measure how far that is from eq. (3) at the rolled view, over a grid of views.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from toon25d.core import euler_to_matrix

from .figures import draw_character, frame_for, new_figure, save_figure, styled
from .samples import Sample, height
from .section import figure_link
from .settings import PaperSettings
from .shapes import area_ratios
from .text import pct, view_label
from .views import grid, views
from .weights import GHOST_ROLL

FIGURE = "fig6-roll-compensation-ghost.png"
POLE_VIEWS = ((90.0, 89.0, 0.0), (0.0, 89.0, 90.0))
INPLANE_ROLLS = (30.0, 90.0)


# --------------------------------------------------------------------------- roll compensation

@dataclass
class RollCompensationNumbers:
    """Blending the roll-only key views over a full turn of roll.

    Attributes
    ----------
    sample : Sample
    rolls : (N,) array
        The turn, degrees (360 left out).
    stats : dict
        ``raw linear`` (linear blending of the drawings as drawn), ``linear`` (after roll compensation),
        ``ARAP`` (ours) -> ``{"min": smallest area ratio, "flipped": flipped triangle-views}``.
    shown : list of int
        Indices into `rolls` of the views the figure draws (rolls `GHOST_ROLL` and 270).
    panels : list
        Per shown view: [(label, shapes)] of the three blends, placed.
    colors, depths : lists of (P, 4) and (P,) arrays
        Ours at the shown views.
    """

    sample: Sample
    rolls: np.ndarray
    stats: dict
    shown: list
    panels: list
    colors: list
    depths: list


def compensation_numbers(ghost: Sample, settings: PaperSettings) -> RollCompensationNumbers:
    """Area ratios of the three blends of the roll-only key views over a turn of roll."""
    model, keys = ghost.model, ghost.model.key_views
    base = keys[0]
    rolls = np.arange(0.0, 360.0, settings.roll_step)
    R = euler_to_matrix(base.yaw, base.pitch, rolls)
    ours = ghost.solver.evaluate(R)
    lin = ghost.solver_with(shapes="linear").evaluate(R)
    # Linear blending of the drawings as drawn (no roll compensation), placed at our anchors.
    raw_local = [np.stack([k.shapes[i] - k.anchors[i] for k in keys]) for i in range(len(model.parts))]
    raw = [np.einsum("nk,kvd->nvd", ours.weights, raw_local[i]) for i in range(len(model.parts))]
    rest = ghost.solver.rest_shapes
    # Areas do not change under a rotation: compare every blend with the rest drawing.
    ratios = {"raw linear": area_ratios(raw, rest, model), "linear": area_ratios(lin.local_shapes, rest, model),
              "ARAP": area_ratios(ours.local_shapes, rest, model)}
    stats = {k: {"min": float(v.min()), "flipped": int((v <= 0).sum())} for k, v in ratios.items()}
    shown = [int(np.argmin(np.abs(rolls - r))) for r in (float(GHOST_ROLL), 270.0)]
    panels = [[("linear, as drawn", [ours.anchors[n, i] + raw[i][n] for i in range(len(model.parts))]),
               ("linear, roll-compensated", [s[n] for s in lin.shapes]),
               ("ARAP, roll-compensated (ours)", [s[n] for s in ours.shapes])] for n in shown]
    return RollCompensationNumbers(ghost, rolls, stats, shown, panels, [ours.colors[n] for n in shown],
                                   [ours.depths[n] for n in shown])


@styled
def compensation_figure(n: RollCompensationNumbers, settings: PaperSettings, out_dir: str | Path) -> str:
    """The three blends at the two shown rolls. Returns the file name."""
    model = n.sample.model
    fig = new_figure(7.4, 5.2)
    axes = fig.subplots(2, 3, squeeze=False)
    # One frame for the blends as drawn and ours, at both rolls.
    frame = frame_for([p[0][1] for p in n.panels] + [p[2][1] for p in n.panels])
    for r, (v, panels) in enumerate(zip(n.shown, n.panels)):
        for c, (label, shapes) in enumerate(panels):
            draw_character(axes[r, c], model, shapes, n.colors[r], n.depths[r], frame, settings,
                           title=f"{label}\nroll {n.rolls[v]:.0f}")
    fig.suptitle(f"{model.name}: blending key views that differ only by roll (eq. (3) weights)", fontsize=9)
    return save_figure(fig, out_dir, FIGURE)


def compensation_prose(n: RollCompensationNumbers) -> list[str]:
    """The roll compensation paragraph (its figure link included), as Markdown lines."""
    stats = n.stats
    return [
        "**Roll compensation.** Each key shape is turned by minus its key view's roll about its anchor before the "
        "blend, and the blended shape is turned by the current roll. Key views that differ only by roll (the "
        "ghost) then blend without the 180 degree ambiguity of polar angles, and for given weights a turn of the "
        "camera about its viewing axis turns the blended shapes exactly (the weights of eq. (3) still change "
        "with the roll: see *Roll in the baked files*). "
        f"Over a full turn of roll ({len(n.rolls)} views) of `{n.sample.name}`, the smallest area ratio "
        f"(blended / rest) is {stats['raw linear']['min']:.3f} for linear blending of the drawings as drawn "
        f"({stats['raw linear']['flipped']} flipped triangle-views), {stats['linear']['min']:.3f} for linear "
        f"blending after roll compensation ({stats['linear']['flipped']} flipped) and {stats['ARAP']['min']:.3f} "
        f"for ours ({stats['ARAP']['flipped']} flipped). The paper does not say how it handles roll in eq. (5).",
        "",
        figure_link(FIGURE),
        "",
    ]


# --------------------------------------------------------------------------- the poles

@dataclass
class PoleRow:
    """One sample at the two `POLE_VIEWS`: their difference in shapes and anchors (% of the height) and weights."""

    name: str
    shape_pct: float
    anchor_pct: float
    weight: float
    rolls: tuple


@dataclass
class PoleNumbers:
    """Two views near pitch 90, `apart` degrees apart, on every sample."""

    apart: float
    rows: list

    @property
    def worst(self) -> PoleRow:
        """The sample whose shapes differ most."""
        return max(self.rows, key=lambda r: r.shape_pct)

    @property
    def jumps(self) -> bool:
        """Whether the shapes jump (differ by more than 1 % of the height)."""
        return self.worst.shape_pct > 1.0


def pole_numbers(samples: Sequence[Sample]) -> PoleNumbers:
    """Roll compensation turns by the Euler roll, which is singular at pitch +-90: measure two nearby views."""
    R1, R2 = views(POLE_VIEWS)
    apart = float(np.degrees(np.arccos(np.clip((np.trace(R1.T @ R2) - 1.0) / 2.0, -1.0, 1.0))))
    rows = []
    for s in samples:
        sol = s.solver.evaluate(np.stack([R1, R2]))
        h = height(s.model)
        shape = max(float(np.abs(sh[0] - sh[1]).max()) for sh in sol.shapes) * 100 / h
        anchor = float(np.abs(sol.anchors[0] - sol.anchors[1]).max()) * 100 / h
        rows.append(PoleRow(s.name, shape, anchor, float(np.abs(sol.weights[0] - sol.weights[1]).max()),
                            tuple(float(r) for r in sol.rolls)))
    return PoleNumbers(apart, rows)


def pole_prose(n: PoleNumbers) -> str:
    """The paragraph on roll compensation near the poles."""
    rows, worst = n.rows, n.worst
    text = (f"**Roll compensation near the poles.** The views {view_label(*POLE_VIEWS[0])} and "
            f"{view_label(*POLE_VIEWS[1])} are {n.apart:.2f} degrees apart; their weights differ by at most "
            f"{max(r.weight for r in rows):.4f} and their anchors by at most "
            f"{pct(max(r.anchor_pct for r in rows))} % of the height, but the turn applied to the blended shapes is "
            f"the Euler roll, {worst.rolls[0]:g} and {worst.rolls[1]:g} degrees, so their shapes differ by "
            + ", ".join(f"{pct(r.shape_pct)} % (`{r.name}`)" for r in rows) + ". ")
    if n.jumps:
        text += ("Near pitch +-90 the split of a rotation into yaw and roll is arbitrary, so the shapes jump "
                 "while everything else is continuous: an open issue of our roll compensation (the paper's eq. (5) "
                 "has no roll term; its shapes turn only through the weights), reported for a fix in core. It affects "
                 "the views near pitch +-90, in the exact solver and in the baked files, which use the same split.")
    else:
        text += "The turn is continuous there: roll compensation has no pole problem."
    return text


# --------------------------------------------------------------------------- in-plane roll

@dataclass
class InplaneRollNumbers:
    """Eq. (3) at rolled views against the roll-0 view turned in the plane, for the models without rolled key views.

    Attributes
    ----------
    rolls : tuple of float
    step : float
        Degrees of the yaw x pitch grid.
    per_sample : list of (str, list of float)
        Sample name, and the worst vertex distance at each roll, % of the height.
    worst : dict or None
        The worst view overall: ``pct``, ``sample``, ``view`` (yaw, pitch, roll), ``key`` (its dominant key
        view), ``angle`` (degrees from it), ``w_exact`` (that key view's eq. (3) weight there), ``w_base`` (its
        weight in the roll-0 cell).
    """

    rolls: tuple
    step: float
    per_sample: list
    worst: Optional[dict]


def inplane_numbers(samples: Sequence[Sample], settings: PaperSettings,
                    rolls: Sequence[float] = INPLANE_ROLLS) -> Optional[InplaneRollNumbers]:
    """The in-plane roll's distance from eq. (3), or None when every model has rolled key views."""
    flat = [s for s in samples if not any(abs(v.roll) > 1e-9 for p in s.model.poses for v in p.views)]
    if not flat:
        return None
    step = settings.grid_step * 3
    angles, _, _ = grid(step)
    per_sample, worst = [], None
    for s in flat:
        base = s.solver.evaluate(views(angles))
        per_roll = []
        for r in rolls:
            rolled = angles.copy()
            rolled[:, 2] = r
            exact = s.solver.evaluate(views(rolled))
            c, si = np.cos(np.radians(r)), np.sin(np.radians(r))
            turn = np.array([[c, -si], [si, c]])
            e = np.max([np.abs(exact.shapes[i] - base.shapes[i] @ turn.T).max(axis=(1, 2))
                        for i in range(len(s.model.parts))], axis=0) * 100 / height(s.model)  # (N,)
            n = int(np.argmax(e))
            per_roll.append(float(e[n]))
            if worst is None or e[n] > worst["pct"]:
                j = int(np.argmax(exact.weights[n, :len(s.model.key_views)]))
                key = s.model.key_views[j]
                cos = (np.trace(key.rotation.T @ exact.rotations[n]) - 1.0) / 2.0
                worst = {"pct": float(e[n]), "sample": s.name, "view": rolled[n], "key": key.name,
                         "angle": float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))),
                         "w_exact": float(exact.weights[n, j]), "w_base": float(base.weights[n, j])}
        per_sample.append((s.name, per_roll))
    return InplaneRollNumbers(tuple(rolls), step, per_sample, worst)


def inplane_prose(n: Optional[InplaneRollNumbers]) -> str:
    """The paragraph on the roll in the baked files (`n` None: every model has rolled key views)."""
    text = ("**Roll in the baked files.** Eq. (3) sees the roll: rolling the camera changes the weights, so the "
            "rolled view is not the roll-0 view turned. A file baked without a roll axis (models whose key views "
            "all have roll 0) plays the roll as an in-plane turn of the whole character, an approximation of the "
            "paper's method (eq. 3 would change the weights with the roll); models with rolled key views (the ghost) "
            "get a roll axis.")
    if n is None:
        return text
    text += (f" Worst vertex distance between the two over a {n.step:g} degree yaw x pitch grid, at roll "
             f"{' / '.join(f'{r:g}' for r in n.rolls)}, in % of the height: "
             + "; ".join(f"`{name}` " + " / ".join(pct(w) for w in per_roll) for name, per_roll in n.per_sample) + ".")
    worst = n.worst
    if worst is not None:
        text += (f" The worst, {pct(worst['pct'])} % (`{worst['sample']}` at "
                 f"{view_label(*worst['view'])}), is {worst['angle']:.0f} degrees from its `{worst['key']}` key view: "
                 f"eq. (3) gives that key view weight {worst['w_exact']:.3f} there, while the roll-0 cell that the "
                 f"in-plane mode turns gives it {worst['w_base']:.3f}. Near a top or bottom key view a roll is "
                 "almost a yaw, so approached with a roll such a key drawing comes back with eq. (3) but not with "
                 "the in-plane mode; away from key views the in-plane mode is what a real 3D object would do (only "
                 "turn), and eq. (3) also changes the drawing.")
    return text
