"""Section 4: eq. (3)'s weights over the view sphere (the paper shows no such field; this figure is ours).

On the sample with the most key view directions we sample every key view's weight over yaw and pitch at
roll 0 and measure which key view dominates where: its share of the view sphere (cos(pitch)-weighted), with
eq. (3) and with Rivers et al.'s barycentric weights, and the smallest largest weight over the samples.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from toon25d.core import rivers_weights, view_weights

from .figures import KEY_COLORS, new_figure, save_figure, styled
from .samples import Sample
from .section import Section, figure_link
from .settings import PaperSettings
from .views import grid, views

TITLE = "4. Weight fields of eq. (3)"
SKIPPED = "No sample has key views from two directions; section skipped.\n"


@dataclass
class WeightFieldNumbers:
    """What section 4 measures.

    Attributes
    ----------
    sample : Sample
    step : float
        Degrees between samples.
    yaws, pitches : 1D arrays
    weights : (Y, P, K) array
        Eq. (3)'s weights at every sample; `rivers` the same for Rivers et al.
    rivers : (Y, P, K) array
    share : list of K float
        Share of the view sphere where each key view has the largest eq. (3) weight; `share_rivers` the same
        for Rivers et al.
    share_rivers : list of K float
    min_top : float
        The smallest, over the samples, of the largest weight.
    """

    sample: Sample
    step: float
    yaws: np.ndarray
    pitches: np.ndarray
    weights: np.ndarray
    rivers: np.ndarray
    share: list
    share_rivers: list
    min_top: float


def figure_name(n: WeightFieldNumbers) -> str:
    """The file name of the section's figure."""
    return f"fig4-weight-fields-{n.sample.name}.png"


def numbers(sample: Sample, settings: PaperSettings) -> WeightFieldNumbers:
    """Both weightings over a yaw x pitch grid at `settings.field_step`, and the dominant key view's share."""
    model, keys = sample.model, sample.model.key_views
    K = len(keys)
    angles, yaws, pitches = grid(settings.field_step)
    R = views(angles)
    key_R = np.stack([k.rotation for k in keys])
    w = view_weights(R, key_R, model.alpha).reshape(len(yaws), len(pitches), K)
    wr = rivers_weights(R, key_R).reshape(len(yaws), len(pitches), K)
    dom, dom_r = w.argmax(axis=-1), wr.argmax(axis=-1)
    area = np.cos(np.radians(pitches))[None, :].repeat(len(yaws), axis=0)
    share = [float(area[dom == j].sum() / area.sum()) for j in range(K)]
    share_r = [float(area[dom_r == j].sum() / area.sum()) for j in range(K)]
    return WeightFieldNumbers(sample, settings.field_step, yaws, pitches, w, wr, share, share_r,
                              float(w.max(axis=-1).min()))


@styled
def figure(n: WeightFieldNumbers, settings: PaperSettings, out_dir: str | Path) -> str:
    """One heat map per key view's weight, then the dominant key view of each weighting. Returns the file name."""
    model, keys = n.sample.model, n.sample.model.key_views
    K = len(keys)
    w = n.weights
    dom, dom_r = n.weights.argmax(axis=-1), n.rivers.argmax(axis=-1)
    panels = K + 2
    cols = min(4, panels)
    rows = -(-panels // cols)
    fig = new_figure(3.1 * cols, 1.95 * rows + 0.4)
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    extent = (-180, 180, -90, 90)
    kyaw = np.array([k.yaw for k in keys])
    kpitch = np.array([k.pitch for k in keys])

    def dress(ax, t):
        ax.set_xlim(-180, 180)
        ax.set_ylim(-90, 90)
        ax.set_xticks([-180, -90, 0, 90, 180])
        ax.set_yticks([-90, 0, 90])
        ax.set_title(t)
        ax.scatter(kyaw, kpitch, s=14, c="white", edgecolors="black", linewidths=0.7, zorder=3)

    im = None
    for j, k in enumerate(keys):
        ax = axes[j]
        im = ax.imshow(w[:, :, j].T, origin="lower", extent=extent, vmin=0.0, vmax=1.0, cmap="viridis",
                       aspect="auto", interpolation="nearest")
        dress(ax, f"w[{k.name}]")
    cmap = ListedColormap([KEY_COLORS[j % len(KEY_COLORS)] for j in range(K)])
    for ax, d, label in ((axes[K], dom, "dominant key view, eq. (3)"),
                         (axes[K + 1], dom_r, "dominant key view, Rivers et al.")):
        ax.imshow(d.T, origin="lower", extent=extent, vmin=-0.5, vmax=K - 0.5, cmap=cmap, aspect="auto",
                  interpolation="nearest")
        dress(ax, label)
    for ax in axes[panels:]:
        ax.axis("off")
    for ax in axes[:panels]:
        ax.set_xlabel("yaw")
        ax.set_ylabel("pitch")
    fig.colorbar(im, ax=axes[:K].tolist(), shrink=0.8, label="weight")
    fig.legend(handles=[Patch(color=KEY_COLORS[j % len(KEY_COLORS)], label=k.name) for j, k in enumerate(keys)],
               loc="outside lower center", ncols=min(K, 8), frameon=False)
    fig.suptitle(f"{model.name}: eq. (3) weights over yaw and pitch at roll 0 (dots: key views), "
                 f"{n.step:g} degree samples", fontsize=9)
    return save_figure(fig, out_dir, figure_name(n))


def prose(n: WeightFieldNumbers) -> str:
    """The section's Markdown: the paper's definition, the share table, and what the fields show."""
    model, keys = n.sample.model, n.sample.model.key_views
    lines = [
        "> **Paper (section 4.2):** \"we employed the camera's rotational matrices ... and compute the weights based "
        "on the Frobenius distance between two rotational matrices of the current view and the j-th key view\", "
        "w_j = phi_j / sum_k phi_k, phi_j = ||R_cur - R_j||_F^alpha, alpha = -4. The paper shows no weight field; "
        "this figure is ours.",
        "",
        f"Sample `{n.sample.path.name}` ({len(keys)} key views, alpha = {model.alpha:g}).",
        "",
        figure_link(figure_name(n)),
        "",
        "| key view | yaw, pitch, roll | share of the view sphere where it dominates, eq. (3) | same, Rivers et al. |",
        "| --- | --- | --- | --- |",
    ] + [f"| `{k.name}` | {k.yaw:.0f}, {k.pitch:.0f}, {k.roll:.0f} | {100 * n.share[j]:.1f} % | "
         f"{100 * n.share_rivers[j]:.1f} % |" for j, k in enumerate(keys)] + [
        "",
        f"- At every sampled view the largest weight is at least {n.min_top:.3f}: views far from every key view "
        "mix several; each key view has weight 1 at itself and the fields vary smoothly.",
        "- Rivers et al.'s weights are barycentric in the yaw/pitch plane: piecewise linear and blind to the roll; "
        "our implementation triangulates the plane without wrapping it, so yaw 180 and -180 are different places "
        "to it (hence the large regions of the key views nearest the seam). Eq. (3) wraps around and sees the roll "
        "(at pitch +-90 a change of yaw is a roll of the top or bottom view, so eq. (3) varies along those rows).",
    ]
    return "\n".join(lines) + "\n"


def section(sample: Optional[Sample], settings: PaperSettings, out_dir: str | Path) -> Section:
    """Section 4 of the report (skipped when no sample has key views from two directions)."""
    if sample is None:
        return Section(TITLE, SKIPPED)
    n = numbers(sample, settings)
    return Section(TITLE, prose(n), n, [figure(n, settings, out_dir)])
