"""The paper's comparisons and statistics, regenerated: figures (PNG) and a Markdown report.

`write_paper_reproduction(out_dir, samples_dir)` reads the sample models, runs the exact
solver with the paper's method and with the methods it compares against, draws one PNG per
figure into `out_dir` and writes ``paper-reproduction.md`` next to them (and, if asked, a
copy elsewhere with its figure links adjusted). Every number in the report is computed here;
the only numbers typed in are the paper's own, quoted as what the paper claims.

One function per figure (`weights_section`, `anchor_key_views_section`,
`anchor_oblique_section`, `shapes_section`, `weight_fields_section`, `table_section`,
`departures_section`), each returning a `Section`: its Markdown (with ``{{fig:NAME}}`` for
figure links) and the numbers it measured, so tests can check them against the solver.

Drawing: character panels come from `toon25d.sheet.rasterize_view` (Pillow), laid out and
annotated with matplotlib's Agg backend and its bundled DejaVu Sans font at fixed sizes, and
saved without a timestamp: the same input gives the same pictures.
"""
import functools
import io
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

import numpy as np

from toon25d.core import (ModelError, SolveOptions, euler_to_matrix, matrix_to_euler, model_precompute,
                          read_model, rivers_weights, triangle_signed_areas, vertex_components, view_weights)

REPORT_NAME = "paper-reproduction.md"

# What the paper prints, quoted as its claims (never our results).
PAPER_GHOST_WEIGHTS = ("0.0145", "0.4928", "0.4928")
PAPER_TABLE_1 = [  # (model, figure, parts, key views, FPS)
    ("Dog", "teaser", 17, "8", "60+"), ("Cat", "results", 18, "4", "60+"), ("Girl", "results", 22, "4", "60+"),
    ("Panda", "3D vs 2.5D", 9, "3", "60+"), ("Bear", "2D vs 2.5D", 9, "4", "60+"),
    ("Boy", "failure", 11, "2", "60+"), ("Ghost", "weights", 6, "3", "60+"),
    ("Walking Cycle", "animation", 11, "2 + 2", "60+"), ("Raccoon Dog", "multilayer", 26, "4", "60+"),
    ("Alien", "multilayer", 26, "4", "60+"), ("Geracho", "multilayer", 27, "3", "60+"),
]
PAPER_MACHINE = "Intel Core i7-5500U CPU @ 2.40GHz, 8 GB RAM, Windows 10 laptop, OpenGL/GLSL"

WEIGHT_METHODS = [  # (solver option, label)
    ("rivers", "Rivers et al."), ("rademacher", "Rademacher"), ("koyama", "Koyama et al."), ("frobenius", "ours, eq. (3)")]
GHOST_ROLL = 135.0
OBLIQUE_VIEWS = [(45.0, 20.0, 0.0), (135.0, 15.0, 0.0), (-60.0, -20.0, 0.0), (-135.0, 35.0, 0.0)]
MARK_COLOR = "#d62728"
KEY_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
              "#17becf", "#d62728"]
DPI = 100


# --------------------------------------------------------------------------- settings

@dataclass(frozen=True)
class PaperSettings:
    """Resolution of the run.

    Attributes
    ----------
    quick : bool
        Coarse grids and small panels (for tests); the committed report uses the full run.
    panel : int
        Pixels per character panel.
    supersample : int
    grid_step : float
        Degrees between views of the yaw x pitch grids (distortion statistics, anchor sweeps).
    field_step : float
        Degrees between samples of the weight-field heat maps.
    roll_step : float
        Degrees between views of the roll sweeps.
    bake_step : float
        Degrees between cells of the exporter's grid for Table 1 (10 is the default grid).
    bake_repeats : int
        Exports per sample; Table 1 gives the fastest (the machine is shared).
    """

    quick: bool = False
    panel: int = 220
    supersample: int = 2
    grid_step: float = 10.0
    field_step: float = 2.0
    roll_step: float = 1.0
    bake_step: float = 10.0
    bake_repeats: int = 2

    @classmethod
    def make(cls, quick):
        if quick:
            return cls(quick=True, panel=120, supersample=1, grid_step=30.0, field_step=10.0, roll_step=5.0,
                       bake_step=45.0, bake_repeats=1)
        return cls()


@dataclass
class Section:
    """One part of the report.

    Attributes
    ----------
    title : str
    markdown : str
        Body; ``{{fig:NAME}}`` stands for the link to figure NAME.
    numbers : dict
        What was measured, for tests and for other sections.
    figures : list of str
        File names written into the output folder.
    """

    title: str
    markdown: str
    numbers: dict = field(default_factory=dict)
    figures: list = field(default_factory=list)


@dataclass
class Sample:
    """A sample model and its default solver."""

    name: str
    path: Path
    model: object
    solver: object

    def solver_with(self, **options):
        if not options:
            return self.solver
        return model_precompute(self.model, SolveOptions(**options))


# --------------------------------------------------------------------------- small helpers

def _write_atomically(path, data):
    """Write bytes through a temporary file in the same folder, then rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


STYLE = {
    "font.family": "DejaVu Sans", "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 8,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 7, "figure.dpi": DPI,
    "savefig.dpi": DPI, "path.simplify": False, "image.interpolation": "nearest",
}


def _matplotlib():
    import matplotlib

    return matplotlib


def _styled(fn):
    """Run a figure-making function under matplotlib's defaults plus `STYLE`, whatever the user's matplotlibrc.

    The settings are restored afterwards; no pyplot and no backend switch (figures are
    `matplotlib.figure.Figure` objects saved through Agg).
    """
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context():
            matplotlib.rcdefaults()
            matplotlib.rcParams.update(STYLE)
            return fn(*args, **kwargs)

    return wrapper


def _new_figure(width, height):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def _save_figure(fig, out_dir, name, written):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    _write_atomically(Path(out_dir) / name, buf.getvalue())
    written.append(name)


def _fmt_w(w):
    return "(" + ", ".join(f"{x:.6f}" for x in w) + ")"


def _fmt_w4(w):
    return "(" + ", ".join(f"{x:.4f}" for x in w) + ")"


def _pct(x):
    """A percentage of the model height, readable from 1e-14 to 100."""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.1e}"
    return f"{x:.3g}"


def _round_half_up(x, places):
    return Decimal(str(x)).quantize(Decimal(1).scaleb(-places), rounding=ROUND_HALF_UP)


def _views(angles):
    """(N, 3) yaw, pitch, roll in degrees -> (N, 3, 3)."""
    a = np.asarray(angles, dtype=float).reshape(-1, 3)
    return euler_to_matrix(a[:, 0], a[:, 1], a[:, 2])


def _view_label(yaw, pitch, roll):
    f = lambda a: f"{a:.0f}" if abs(a - round(a)) < 1e-9 else f"{a:.1f}"
    return f"yaw {f(yaw)}, pitch {f(pitch)}" + (f", roll {f(roll)}" if abs(roll) > 1e-9 else "")


def _height(model):
    return max(model.height, 1e-12)


def _key_directions(model):
    """Camera directions (K, 3) of the first pose's key views."""
    return np.stack([v.rotation[2] for v in model.key_views])


def _distinct_directions(model):
    dirs = _key_directions(model)
    keep = []
    for d in dirs:
        if all(np.linalg.norm(d - k) > 1e-6 for k in keep):
            keep.append(d)
    return len(keep)


def _grid(step, roll=0.0):
    """A yaw x pitch grid at cell centers: (N, 3) angles."""
    yaws = -180.0 + step * (np.arange(round(360 / step)) + 0.5)
    pitches = -90.0 + step * (np.arange(round(180 / step)) + 0.5)
    y, p = np.meshgrid(yaws, pitches, indexing="ij")
    return np.column_stack([y.ravel(), p.ravel(), np.full(y.size, roll)]), yaws, pitches


def _midpoints(model):
    """Geodesic midpoints of every pair of the first pose's key views: list of ((j, k), (3, 3))."""
    from scipy.spatial.transform import Rotation, Slerp

    keys = model.key_views
    out = []
    for j in range(len(keys)):
        for k in range(j + 1, len(keys)):
            r = Rotation.from_matrix(np.stack([keys[j].rotation, keys[k].rotation]))
            out.append(((j, k), Slerp([0.0, 1.0], r)([0.5]).as_matrix()[0]))
    return out


def _not_key(model, R):
    """Mask of rotations that are not (within 1e-6) a key view of the first pose."""
    keys = np.stack([v.rotation for v in model.key_views])
    d = np.linalg.norm((R[:, None] - keys[None]).reshape(len(R), len(keys), 9), axis=-1)
    return d.min(axis=1) > 1e-6


# --------------------------------------------------------------------------- drawing

@dataclass(frozen=True)
class Frame:
    """The square of model space a panel shows."""

    center: tuple
    half: float

    @property
    def extent(self):
        cx, cy = self.center
        return (cx - self.half, cx + self.half, cy - self.half, cy + self.half)


def frame_for(shape_sets, margin=0.07):
    """One frame that holds every shape of every view given: iterable of lists of (n, 2) arrays."""
    pts = np.concatenate([s for shapes in shape_sets for s in shapes])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = 0.5 * float((hi - lo).max()) / (1.0 - 2 * margin)
    mid = 0.5 * (lo + hi)
    return Frame((float(mid[0]), float(mid[1])), max(half, 1e-9))


def draw_character(ax, model, shapes, colors, depths, frame, settings, title=None):
    """Rasterize one view of a model into a matplotlib axes, in model coordinates."""
    from toon25d.sheet import rasterize_view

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


def _outline(ax, vertices, triangles, **style):
    """Draw the boundary edges of a triangle mesh."""
    from collections import Counter

    edges = Counter()
    for t in triangles:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            edges[(min(a, b), max(a, b))] += 1
    for (a, b), n in sorted(edges.items()):
        if n == 1:
            ax.plot(vertices[[a, b], 0], vertices[[a, b], 1], **style)


def _sol_view(sol, n):
    return [s[n] for s in sol.shapes], sol.colors[n], sol.depths[n]


# --------------------------------------------------------------------------- samples

def load_samples(samples_dir):
    """Every ``*.toon.json`` in a folder, solved with the default options.

    Returns
    -------
    samples : list of Sample
        Sorted by file name.
    skipped : list of (str, str)
        File name and the reason it could not be read.
    """
    folder = Path(samples_dir)
    samples, skipped = [], []
    for path in sorted(folder.glob("*.toon.json")):
        try:
            model = read_model(path)
        except ModelError as e:
            skipped.append((path.name, str(e.problems[0]) if e.problems else "invalid"))
            continue
        except (OSError, ValueError) as e:
            skipped.append((path.name, str(e)))
            continue
        samples.append(Sample(path.name[: -len(".toon.json")], path, model, model_precompute(model)))
    return samples, skipped


def pick_ghost(samples):
    """The sample whose key views differ only by roll: ``ghost`` if present."""
    for s in samples:
        if s.name == "ghost":
            return s
    for s in samples:
        if len(s.model.key_views) >= 2 and _distinct_directions(s.model) == 1:
            return s
    return None


def _is_ear(name):
    """``ear``, ``ear_l``, ``left_ear``, ``ears``: not ``gear`` or ``heart``."""
    return re.search(r"(^|[_\-\s])ears?($|[_\-\s])", name.lower()) is not None


def marked_parts(model, solver):
    """Indices of the parts the anchor figures mark: the ears, else the two most distorted parts."""
    ears = [i for i, p in enumerate(model.parts) if _is_ear(p.name)]
    if ears:
        return ears, "parts named *ear*"
    d = np.linalg.norm(solver.poses[0].distortions, axis=-1).max(axis=0)
    order = [int(i) for i in np.argsort(-d, kind="stable")[:2] if d[i] > 0]
    return order, "the most distorted parts (no part is named *ear*)"


def pick_anchor_sample(samples):
    """The mouse-like sample (round ears, distorted anchors)."""
    def distortion(s):
        return float(np.linalg.norm(s.solver.poses[0].distortions, axis=-1).max()) / _height(s.model)

    usable = [s for s in samples if _distinct_directions(s.model) >= 2]
    if not usable:
        return None
    for s in usable:
        if s.name.startswith("mouse"):
            return s
    eared = [s for s in usable if any(_is_ear(p.name) for p in s.model.parts)]
    pool = eared or usable
    # Single-pose models first (the figures show the first pose); ties: the first by name.
    return max(pool, key=lambda s: (not s.model.posed, distortion(s)))


def pick_field_sample(samples, preferred=None):
    """The sample with the most distinct key view directions (ties: the anchor sample, single-pose, first by name)."""
    usable = [s for s in samples if _distinct_directions(s.model) >= 2]
    if not usable:
        return None
    return max(usable, key=lambda s: (_distinct_directions(s.model), s is preferred, not s.model.posed))


# --------------------------------------------------------------------------- 1. weights

def _closed_form_roll_weights(key_rolls, roll, alpha):
    """Eq. (3) for key views that differ only by roll: ||Rz(a) - Rz(b)||_F = 2 sqrt(1 - cos(a - b))."""
    d = 2.0 * np.sqrt(1.0 - np.cos(np.radians(np.asarray(key_rolls) - roll)))
    phi = d ** alpha
    return phi / phi.sum()


@_styled
def weights_section(ghost, settings, out_dir, written):
    """The paper's weight-comparison figure: roll-only key views, a view at roll 135."""
    title = "1. Weight computation: key views that differ only by roll"
    if ghost is None:
        return Section(title, "No sample has key views that differ only by roll; section skipped.\n")
    model = ghost.model
    keys = model.key_views
    K = len(keys)
    h = _height(model)
    key_rolls = np.array([k.roll for k in keys])
    base = keys[0]
    R135 = euler_to_matrix(base.yaw, base.pitch, GHOST_ROLL)
    sweep = np.arange(0.0, 360.0 + 1e-9, settings.roll_step)
    R_sweep = euler_to_matrix(base.yaw, base.pitch, sweep)
    R_keys = np.stack([k.rotation for k in keys])

    results = {}
    for option, label in WEIGHT_METHODS:
        solver = ghost.solver_with(weights=option) if option != "frobenius" else ghost.solver
        at = solver.evaluate(R135)
        curve = solver.evaluate(R_sweep).weights
        at_keys = solver.evaluate(R_keys)
        err = [max(float(np.abs(at_keys.shapes[i][j] - keys[j].shapes[i]).max()) for i in range(len(model.parts)))
               for j in range(K)]
        results[option] = {"label": label, "weights": at.weights[0].copy(), "sol": at, "curve": curve,
                           "key_error_pct": [100.0 * e / h for e in err],
                           "distinct_rows": int(len(np.unique(np.round(curve[sweep < 360.0], 9), axis=0)))}
    ours = results["frobenius"]["weights"]
    closed = _closed_form_roll_weights(key_rolls, GHOST_ROLL, model.alpha)

    # Figure: key views; the four methods at roll 135; weights over the roll.
    fig = _new_figure(10.0, 8.6)
    gs = fig.add_gridspec(3, 4, height_ratios=[1.0, 1.12, 0.9])
    key_sol = ghost.solver.evaluate(R_keys)
    shapes_all = [k.shapes for k in keys] + [[s[0] for s in r["sol"].shapes] for r in results.values()]
    frame = frame_for(shapes_all)
    for j, k in enumerate(keys[:3]):
        ax = fig.add_subplot(gs[0, j])
        draw_character(ax, model, k.shapes, k.colors, key_sol.depths[j], frame, settings,
                       title=f"key view {k.name}\n(roll {k.roll:.0f}, input)")
    ax = fig.add_subplot(gs[0, 3])
    ax.axis("off")
    ax.text(0.0, 0.5, f"{model.name}: {K} key views that\nsee it from the same\ndirection "
            f"(yaw {base.yaw:.0f}, pitch {base.pitch:.0f});\nbelow: every method at\nroll {GHOST_ROLL:.0f}, "
            "and the weights\nover a full turn of roll", va="center", ha="left", transform=ax.transAxes)
    for c, (option, label) in enumerate(WEIGHT_METHODS):
        r = results[option]
        ax = fig.add_subplot(gs[1, c])
        shapes, colors, depths = _sol_view(r["sol"], 0)
        draw_character(ax, model, shapes, colors, depths, frame, settings,
                       title=f"({'abcd'[c]}) {label}\nw = {_fmt_w4(r['weights'])}")
    for c, (option, label) in enumerate(WEIGHT_METHODS):
        r = results[option]
        ax = fig.add_subplot(gs[2, c])
        for j, k in enumerate(keys):
            # Dashes of their own, so that curves lying on each other stay visible.
            ax.plot(sweep, r["curve"][:, j], color=KEY_COLORS[j % len(KEY_COLORS)], lw=1.4, label=k.name,
                    ls=("-", (0, (5, 3)), (0, (1, 2)))[j % 3])
        ax.axvline(GHOST_ROLL, color="0.4", lw=0.8, ls="--")
        for kr in key_rolls:
            ax.axvline(kr % 360, color="0.8", lw=0.6)
        ax.set_xlim(0, 360)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xticks([0, 90, 180, 270, 360])
        ax.set_xlabel("camera roll (degrees)")
        if c == 0:
            ax.set_ylabel("weight")
            ax.legend(loc="upper right", frameon=False)
        ax.set_title(label)
    fig.suptitle(f"Weights at a view rolled by {GHOST_ROLL:.0f} degrees ({model.name} sample)")
    name = "fig1-weights-ghost.png"
    _save_figure(fig, out_dir, name, written)

    w0_4 = _round_half_up(ours[0], 4)
    paper_rest = (Decimal(1) - Decimal(PAPER_GHOST_WEIGHTS[0])) / 2
    lines = [
        "> **Paper (section 5.2, weight-comparison figure):** the key views are \"the front view (regular attitude) "
        "and two attitudes rotated at 90 and 180 degrees around the Z-axis ... Rivers's system constructs a "
        "Delaunay triangulation of key viewpoints in a 2D parameterization of the angle space (i.e., yaw and pitch) "
        "... Rademacher's method directly constructs a convex hull of the key viewpoints in 3D space. Therefore, "
        "in the case of the above key viewpoints which have the same yaw and pitch angles and positions, these "
        "methods cannot compute the blending weights at all. Koyama's method relies only on an angle between the "
        "viewing ray and key viewpoint position, so their system equally blends all of the above data and shows an "
        "inappropriate rotation result. ... by using our blending method, plausible results can still be obtained.\" "
        f"The figure prints our method's weights at roll {GHOST_ROLL:.0f} as "
        f"({', '.join(PAPER_GHOST_WEIGHTS)}).",
        "",
        f"Sample `{ghost.path.name}`: {len(model.parts)} parts, key views "
        + ", ".join(f"`{k.name}` (roll {k.roll:.0f})" for k in keys)
        + f", all seen from yaw {base.yaw:.0f}, pitch {base.pitch:.0f}; the view is roll {GHOST_ROLL:.0f}, "
        f"alpha = {model.alpha:g}.",
        "",
        "{{fig:" + name + "}}",
        "",
        f"| method | weights at roll {GHOST_ROLL:.0f} ({', '.join(k.name for k in keys)}) | different weight rows over "
        f"a full turn of roll ({int((sweep < 360.0).sum())} views) | worst vertex error at the key views "
        f"({', '.join(k.name for k in keys)}), % of model height |",
        "| --- | --- | --- | --- |",
    ]
    for option, label in WEIGHT_METHODS:
        r = results[option]
        lines.append(f"| {label} | {_fmt_w(r['weights'])} | {r['distinct_rows']} | "
                     + ", ".join(_pct(e) for e in r["key_error_pct"]) + " |")
    lines.append(f"| paper, eq. (3) | ({', '.join(PAPER_GHOST_WEIGHTS)}) | | |")
    lines += [
        "",
        f"**Ours, eq. (3), at roll {GHOST_ROLL:.0f}: w = {_fmt_w(ours)}** "
        f"(closed form for roll-only key views, phi_j = (2 sqrt(1 - cos(roll - roll_j)))^alpha: {_fmt_w(closed)}).",
        "",
        f"- *Matches the paper, up to its rounding.* Rounded to four places our first weight is {w0_4}, the "
        f"paper's. The other two are {_round_half_up(ours[1], 4)}, not {PAPER_GHOST_WEIGHTS[1]}: the paper's "
        f"{PAPER_GHOST_WEIGHTS[1]} is (1 - {PAPER_GHOST_WEIGHTS[0]}) / 2 = {paper_rest.normalize()}, rounded half "
        f"up, computed from its already rounded first weight, while (1 - {ours[0]:.6f}) / 2 = "
        f"{(1 - ours[0]) / 2:.6f}.",
    ]
    rv, rd, ko = results["rivers"], results["rademacher"], results["koyama"]
    same = lambda r: r["distinct_rows"] == 1
    lines.append(
        f"- *Rivers et al. and Rademacher cannot tell these key views apart:* their weights "
        + ("are the same at every roll" if same(rv) and same(rd) else "change with roll only through the fallbacks")
        + f" ({rv['distinct_rows']} and {rd['distinct_rows']} different weight rows over the turn). "
        "The paper says they \"cannot compute the blending weights at all\": the three key views are one point of "
        "their yaw/pitch plane (one camera direction), so there is no triangle to be inside. Our implementations "
        "give all the weight to the first of the coincident key views instead of failing, so (a) and (b) draw the "
        f"`{keys[0].name}` drawing turned by the roll, and miss the other key drawings by up to "
        f"{_pct(max(rv['key_error_pct']))} % of the model height at their own key views.")
    ko_hit = sum(e < 1e-6 for e in ko["key_error_pct"])
    lines.append(
        f"- *Koyama et al. blends them equally:* {_fmt_w(ko['weights'])} at roll {GHOST_ROLL:.0f} and at every "
        f"other roll ({ko['distinct_rows']} weight row{'s' if ko['distinct_rows'] != 1 else ''}), so it reproduces "
        + ("none" if ko_hit == 0 else f"only {ko_hit}") + f" of the {K} key views (its smallest error there is "
        f"{_pct(min(ko['key_error_pct']))} %, its largest {_pct(max(ko['key_error_pct']))} % of the height), as the "
        "paper says.")
    lines.append(
        f"- *Eq. (3) separates them:* the weights follow the roll ({results['frobenius']['distinct_rows']} "
        f"different rows), and " + ("every key view comes back" if max(results['frobenius']['key_error_pct']) < 1e-6
                                    else "yet *not every key view comes back*")
        + f" (worst error {_pct(max(results['frobenius']['key_error_pct']))} % of the height).")
    lines.append(
        "- Unlike the paper's figure, (a) to (c) here are turned by the current roll: our roll compensation "
        "(see the departures below) rotates every blended shape by the view's roll, whatever the weights.")
    numbers = {"ours": ours.tolist(), "closed_form": closed.tolist(),
               "methods": {o: {"weights": r["weights"].tolist(), "key_error_pct": r["key_error_pct"],
                               "distinct_rows": r["distinct_rows"]} for o, r in results.items()}}
    return Section(title, "\n".join(lines) + "\n", numbers, [name])


# --------------------------------------------------------------------------- 2. anchors

@_styled
def anchor_key_views_section(sample, settings, out_dir, written):
    """3D anchors without distortion vs ours, at the key views, the ears marked."""
    title = "2a. Anchors at the key views: 3D anchors without distortion vs ours"
    if sample is None:
        return Section(title, "No sample has key views from two directions; section skipped.\n")
    model, keys = sample.model, sample.model.key_views
    h = _height(model)
    marked, why = marked_parts(model, sample.solver)
    R_keys = np.stack([k.rotation for k in keys])
    methods = [("3d", "3D anchors, no distortion"), ("distorted", "ours, eq. (4)")]
    sols = {m: sample.solver_with(anchors=m).evaluate(R_keys) if m != "distorted" else sample.solver.evaluate(R_keys)
            for m, _ in methods}
    v_in = np.stack([k.anchors for k in keys])  # (K, P, 2)
    errors = {m: np.linalg.norm(sols[m].anchors - v_in, axis=-1) for m, _ in methods}  # (K, P)

    K = len(keys)
    fig = _new_figure(max(2.3 * K, 6.0), 5.4)
    frame = frame_for([[s[j] for s in sols[m].shapes] for m, _ in methods for j in range(K)] + [k.shapes for k in keys])
    axes = fig.subplots(2, K, squeeze=False)
    for r, (m, label) in enumerate(methods):
        for j, k in enumerate(keys):
            ax = axes[r, j]
            shapes, colors, depths = _sol_view(sols[m], j)
            e = errors[m][j, marked].max() if marked else 0.0
            draw_character(ax, model, shapes, colors, depths, frame, settings,
                           title=f"{label}\n{k.name}: marked error {_pct(100 * e / h)} %")
            for i in marked:
                _outline(ax, k.shapes[i], model.parts[i].triangles, color=MARK_COLOR, lw=0.9, ls="--")
                ax.plot(*v_in[j, i], marker="s", ms=5, mfc="none", mec=MARK_COLOR, mew=1.2)
                ax.plot(*sols[m].anchors[j, i], marker="x", ms=5, color="black", mew=1.2)
    fig.suptitle(f"{model.name}: key views reproduced; red dashes: the input drawing of the marked parts, "
                 "red square: input anchor, black x: computed anchor", fontsize=8)
    name = f"fig2a-anchors-key-views-{sample.name}.png"
    _save_figure(fig, out_dir, name, written)

    marked_names = ", ".join(f"`{model.parts[i].name}`" for i in marked) or "none"
    lines = [
        "> **Paper (section 5.1.1):** \"in case that the input parts (red square) do not correspond to any real 3D "
        "positions, the generated results without VDD do not match even the input and are difficult to handle the "
        "position displacements in its key views. On the other hand, by using our method, the plausible positions "
        "can still be obtained.\"",
        "",
        f"Sample `{sample.path.name}`: {len(model.parts)} parts, key views "
        + ", ".join(f"`{k.name}` ({_view_label(k.yaw, k.pitch, k.roll)})" for k in keys)
        + f". Marked: {marked_names} ({why}).",
        "",
        "{{fig:" + name + "}}",
        "",
        "Anchor error at the key views, ||computed anchor - input anchor v_j||, in % of the model height "
        f"({h:.4g} model units):",
        "",
        "| key view | 3D, no distortion: marked parts | 3D: all parts, worst | ours: marked parts | ours: all parts, worst |",
        "| --- | --- | --- | --- | --- |",
    ]
    for j, k in enumerate(keys):
        cell = lambda m, idx: _pct(100 * errors[m][j, idx].max() / h) if len(idx) else "n/a"
        lines.append(f"| `{k.name}` | {cell('3d', marked)} | {cell('3d', list(range(len(model.parts))))} | "
                     f"{cell('distorted', marked)} | {cell('distorted', list(range(len(model.parts))))} |")
    undistorted = _undistorted_parts(sample.solver, h)
    worst_undistorted = float(errors["3d"][:, undistorted].max()) / h * 100 if undistorted else 0.0
    worst3d = float(errors["3d"].max()) / h * 100
    worst_ours = float(errors["distorted"].max()) / h * 100
    worst_marked = float(errors["3d"][:, marked].max()) / h * 100 if marked else 0.0
    lines += [
        "",
        f"- *Matches the paper:* without the distortions the anchors miss the input by up to {_pct(worst3d)} % of "
        f"the height ({_pct(worst_marked)} % for the marked parts); with them "
        + (f"every key view's anchors come back (worst {_pct(worst_ours)} %, rounding)." if worst_ours < 1e-6 else
           f"the anchors still miss by up to {_pct(worst_ours)} %: *this does not match the paper*."),
        "- The 3D anchor is eq. (1)'s least-squares point, so without distortion the error is spread over the key "
        "views" + (f"; the {len(undistorted)} parts that really sit at a 3D point (distortions under 0.1 % of the "
                   f"height) are within {_pct(worst_undistorted)} % either way." if undistorted else "."),
    ]
    numbers = {"worst_3d_pct": worst3d, "worst_ours_pct": worst_ours, "worst_marked_3d_pct": worst_marked,
               "marked": [model.parts[i].name for i in marked]}
    return Section(title, "\n".join(lines) + "\n", numbers, [name])


def _undistorted_parts(solver, height):
    d = np.linalg.norm(solver.poses[0].distortions, axis=-1).max(axis=0)
    return [int(i) for i in np.nonzero(d < 1e-3 * height)[0]]


@_styled
def anchor_oblique_section(sample, settings, out_dir, written):
    """Eq. (8) (pure 2D interpolation) vs ours at oblique views; anchor paths over a turn."""
    title = "2b. Anchors at oblique views: 2D interpolation, eq. (8), vs ours"
    if sample is None:
        return Section(title, "No sample has key views from two directions; section skipped.\n")
    model = sample.model
    h = _height(model)
    marked, _ = marked_parts(model, sample.solver)
    R_obl = _views(OBLIQUE_VIEWS)
    variants = [  # (key, label, options)
        ("2d_rivers", "eq. (8), Rivers et al. weights", {"anchors": "2d", "weights": "rivers"}),
        ("2d", "eq. (8), eq. (3) weights", {"anchors": "2d"}),
        ("3d", "3D anchors, no distortion", {"anchors": "3d"}),
        ("ours", "ours, eq. (4)", {}),
    ]
    solvers = {key: sample.solver_with(**opt) for key, _, opt in variants}
    sols = {key: solvers[key].evaluate(R_obl) for key, _, _ in variants}
    shown = ["2d_rivers", "ours"]
    fig = _new_figure(2.3 * len(OBLIQUE_VIEWS), 5.4)
    frame = frame_for([[s[n] for s in sols[k].shapes] for k in shown for n in range(len(R_obl))])
    axes = fig.subplots(2, len(OBLIQUE_VIEWS), squeeze=False)
    labels = {key: label for key, label, _ in variants}
    for r, key in enumerate(shown):
        for n, view in enumerate(OBLIQUE_VIEWS):
            ax = axes[r, n]
            shapes, colors, depths = _sol_view(sols[key], n)
            draw_character(ax, model, shapes, colors, depths, frame, settings,
                           title=f"({'ab'[r]}) {labels[key]}\n{_view_label(*view)}")
            for i in marked:
                ax.plot(*sols[key].anchors[n, i], marker="x", ms=5, color="black", mew=1.2)
    fig.suptitle(f"{model.name} at oblique views (black x: anchors of the marked parts)", fontsize=8)
    name = f"fig2b-anchors-oblique-{sample.name}.png"
    _save_figure(fig, out_dir, name, written)

    # Anchor paths over a full turn of yaw at pitch 0 and over the grid.
    yaws = np.arange(-180.0, 180.0 + 1e-9, settings.grid_step / 5.0)
    R_turn = euler_to_matrix(yaws, 0.0, 0.0)
    turn = {key: solvers[key].evaluate(R_turn) for key in ("2d", "3d", "ours")}
    undistorted = _undistorted_parts(sample.solver, h)
    # The undistorted part that swings most when the model turns about its vertical axis.
    a3 = sample.solver.poses[0].anchors_3d
    plain = sorted((i for i in undistorted if i not in marked), key=lambda i: (-np.hypot(a3[i, 0], a3[i, 2]), i))[:1]
    parts = (marked[:2] + plain) or [0]
    fig2 = _new_figure(3.2 * len(parts), 2.9)
    axes2 = fig2.subplots(1, len(parts), squeeze=False)[0]
    styles = {"2d": ("eq. (8), eq. (3) weights", "#ff7f0e", "-"), "3d": ("3D, no distortion", "#7f7f7f", ":"),
              "ours": ("ours, eq. (4)", "#1f77b4", "-")}
    key_yaws = [k.yaw for k in model.key_views if abs(k.pitch) < 1e-9 and abs(k.roll) < 1e-9]
    for ax, i in zip(axes2, parts):
        for key, (label, color, ls) in styles.items():
            ax.plot(yaws, turn[key].anchors[:, i, 0], color=color, ls=ls, lw=1.4, label=label)
        for y in key_yaws:
            ax.axvline(y, color="0.85", lw=0.8)
        ax.set_xlim(-180, 180)
        ax.set_xticks([-180, -90, 0, 90, 180])
        ax.set_xlabel("yaw (degrees), pitch 0")
        ax.set_ylabel("anchor x (model units)")
        tag = "marked" if i in marked else "undistorted"
        ax.set_title(f"{model.parts[i].name} ({tag})")
    axes2[0].legend(loc="best", frameon=False)
    fig2.suptitle(f"{model.name}: anchor x over a full turn (grey lines: key views at pitch 0)", fontsize=8)
    name2 = f"fig2c-anchor-paths-{sample.name}.png"
    _save_figure(fig2, out_dir, name2, written)

    grid, _, _ = _grid(settings.grid_step)
    R_grid = _views(grid)
    R_grid = R_grid[_not_key(model, R_grid)]
    gsol = {key: solvers[key].evaluate(R_grid) for key, _, _ in variants}
    rows, worst_proj = [], {}
    for key, label, _ in variants:
        d_ours = np.linalg.norm(gsol[key].anchors - gsol["ours"].anchors, axis=-1)
        if undistorted:
            proj = np.einsum("nab,pb->npa", R_grid[:, :2, :], sample.solver.poses[0].anchors_3d[undistorted])
            d_proj = np.linalg.norm(gsol[key].anchors[:, undistorted] - proj, axis=-1)
            proj_cell = f"{_pct(100 * d_proj.mean() / h)} / {_pct(100 * d_proj.max() / h)}"
            worst_proj[key] = 100 * float(d_proj.max()) / h
        else:
            proj_cell = "n/a"
        rows.append((label, f"{_pct(100 * d_ours.mean() / h)} / {_pct(100 * d_ours.max() / h)}", proj_cell))
    lines = [
        "> **Paper (section 5.1.1):** eq. (8), v_cur = sum_j w_j v_j with Rivers's weights, is \"a version that "
        "Rivers et al. used to compute anchor positions that do not correspond to any real 3D position ... As "
        "expected, it is difficult for the 2D-space interpolation to represent 3D-like rotations across different "
        "views, such as out-of-plane rotation. In contrast, our anchor estimation achieves 3D-like movements because "
        "of the 3D-space anchor.\"",
        "",
        "{{fig:" + name + "}}",
        "",
        "{{fig:" + name2 + "}}",
        "",
        f"Over the yaw x pitch grid at a {settings.grid_step:g} degree step ({len(R_grid)} views, key views left "
        "out), anchor distances in % of the model height, mean / worst:",
        "",
        "| anchors | from ours | undistorted parts: from their projected 3D point Pi(R v) |",
        "| --- | --- | --- |",
    ] + [f"| {a} | {b} | {c} |" for a, b, c in rows] + [
        "",
        (f"- *Matches the paper:* the {len(undistorted)} undistorted parts (distortions under 0.1 % of the height: "
         "they really sit at a 3D point) follow the 3D rotation with ours (worst "
         f"{_pct(worst_proj.get('ours', 0.0))} %, their leftover distortion) but not with eq. (8) (worst "
         f"{_pct(worst_proj.get('2d_rivers', 0.0))} % with Rivers et al.'s weights), which only slides the anchors "
         "between their key positions: in the paths above it flattens between key views instead of following the "
         "turn." if undistorted else "- No part of this sample is undistorted, so there is no 3D path to compare "
         "with; the paths above still show eq. (8) flattening between key views."),
        "- Figure (a) uses Rivers et al.'s weights, as the paper's eq. (8) does; the table also gives eq. (8) with "
        "our weights, which isolates the anchor term (the shapes are then the same as ours).",
    ]
    numbers = {"rows": rows, "undistorted": [model.parts[i].name for i in undistorted]}
    return Section(title, "\n".join(lines) + "\n", numbers, [name, name2])


# --------------------------------------------------------------------------- 3. shapes

def _area_ratios(local_shapes, rest_shapes, model):
    """Per view, the area ratio blended / rest of every triangle of every part: (N, F_total)."""
    out = []
    for i, part in enumerate(model.parts):
        rest = triangle_signed_areas(rest_shapes[i], part.triangles)
        out.append(triangle_signed_areas(local_shapes[i], part.triangles) / rest[None])
    return np.concatenate(out, axis=1)


def _stats_views(model, settings):
    """The in-between views of the distortion statistics.

    Returns
    -------
    R : (N, 3, 3) array
    labels : list of N str
        What each view is ("grid", "roll sweep", "halfway A - B").
    """
    grid, _, _ = _grid(settings.grid_step)
    R, labels = [_views(grid)], ["grid"] * len(grid)
    keys = model.key_views
    if any(abs(k.roll) > 1e-9 for k in keys):
        rolls = np.arange(0.0, 360.0, settings.roll_step * 2)
        for k in keys:
            R.append(euler_to_matrix(k.yaw, k.pitch, rolls))
            labels += [f"roll sweep of {k.name}"] * len(rolls)
    for (j, k), m in _midpoints(model):
        R.append(m[None])
        labels.append(f"halfway {keys[j].name} - {keys[k].name}")
    R = np.concatenate(R)
    keep = _not_key(model, R)
    return R[keep], [lab for lab, k in zip(labels, keep) if k]


def shape_stats(sample, settings):
    """Area ratios of linear blending and ARAP at in-between views."""
    model = sample.model
    R, _ = _stats_views(model, settings)
    lin_solver = sample.solver_with(shapes="linear")
    out = {"views": len(R), "triangles": int(sum(len(p.triangles) for p in model.parts))}
    for key, solver in (("linear", lin_solver), ("arap", sample.solver)):
        ratios = _area_ratios(solver.evaluate(R).local_shapes, sample.solver.rest_shapes, model)
        flipped = ratios <= 0
        bounds = np.cumsum([len(p.triangles) for p in model.parts])
        out[key] = {"min": float(ratios.min()), "mean": float(ratios.mean()), "flipped": int(flipped.sum()),
                    "views_with_flip": int(flipped.any(axis=1).sum()), "view_min": ratios.min(axis=1),
                    "view_worst_part": np.searchsorted(bounds, ratios.argmin(axis=1), side="right")}
    key_local = [np.stack([b.key_shapes[j] for j in range(len(model.key_views))]) for b in sample.solver.poses[0].blends]
    kr = _area_ratios(key_local, sample.solver.rest_shapes, model)
    out["keys"] = {"min": float(kr.min()), "max": float(kr.max())}
    return out


def _ratio_panel(ax, part, shape, rest, frame, title, norm, cmap):
    """One part's triangles colored by log2 of their area ratio (flipped ones black)."""
    from matplotlib.collections import PolyCollection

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


@_styled
def shapes_section(samples, settings, out_dir, written):
    """Linear vertex blending vs ARAP at views between key views, with measured distortion."""
    title = "3. Shapes: linear vertex blending vs ARAP, eq. (5)"
    usable = [s for s in samples if len(s.model.key_views) >= 2]
    if not usable:
        return Section(title, "No sample has two key views; section skipped.\n")
    stats = {s.name: shape_stats(s, settings) for s in usable}
    # The figure: one column per sample where linear blending shrinks a triangle beyond anything its key
    # drawings have, worst first, each at its in-between view where it shrinks one most.
    shown = sorted((s for s in usable if stats[s.name]["linear"]["min"] < stats[s.name]["keys"]["min"] - 1e-6),
                   key=lambda s: (stats[s.name]["linear"]["min"], s.name))[:5]
    if not shown:
        shown = [min(usable, key=lambda s: (stats[s.name]["linear"]["min"], s.name))]
    import matplotlib as mpl
    from matplotlib.colors import Normalize

    norm = Normalize(-2.0, 2.0)
    cmap = mpl.colormaps["RdBu_r"]
    cols = len(shown)
    fig = _new_figure(2.5 * cols + 0.9, 10.4)
    axes = fig.subplots(4, cols, squeeze=False)
    for c, sample in enumerate(shown):
        model = sample.model
        R_all, labels = _stats_views(model, settings)
        n = int(np.argmin(stats[sample.name]["linear"]["view_min"]))
        R_fig = R_all[n:n + 1]
        lin = sample.solver_with(shapes="linear").evaluate(R_fig)
        arap = sample.solver.evaluate(R_fig)
        rest = sample.solver.rest_shapes
        yaw, pitch, roll = matrix_to_euler(R_fig[0])
        frame = frame_for([[s[0] for s in sol.shapes] for sol in (lin, arap)])
        # Zoom on the part holding linear blending's worst triangle.
        worst_part = int(stats[sample.name]["linear"]["view_worst_part"][n])
        part = model.parts[worst_part]
        zoom = frame_for([[lin.shapes[worst_part][0]], [arap.shapes[worst_part][0]]], margin=0.1)
        for r, (sol, label) in enumerate(((lin, "linear"), (arap, "ARAP, ours"))):
            shapes, colors, depths = _sol_view(sol, 0)
            draw_character(axes[2 * r, c], model, shapes, colors, depths, frame, settings,
                           title=f"{model.name}, {label}\n{labels[n]}\n{_view_label(yaw, pitch, roll)}")
            ratio = (triangle_signed_areas(sol.local_shapes[worst_part][0], part.triangles)
                     / triangle_signed_areas(rest[worst_part], part.triangles))
            _ratio_panel(axes[2 * r + 1, c], part, shapes[worst_part], rest[worst_part], zoom,
                         f"{label}, {part.name}:\nmin ratio {ratio.min():.3f}, {int((ratio <= 0).sum())} flipped",
                         norm, cmap)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, ax=axes[:, -1].tolist(), shrink=0.5, label="log2(area / rest area); black: flipped")
    cb.set_ticks([-2, -1, 0, 1, 2])
    fig.suptitle("Each sample at the in-between view where linear blending shrinks a triangle most; rows 2 and 4 "
                 "zoom on that triangle's part", fontsize=9)
    name = "fig3-shapes.png"
    _save_figure(fig, out_dir, name, written)

    lines = [
        "> **Paper (section 5.1.2):** Rivers et al. \"interpolate the key shapes ... by using a linear vertex "
        "interpolation. However, their method cannot prevent local distortions in the intermediate shapes because "
        "the intermediate shapes do not consider the rotational and stretching components. In contrast, our "
        "interface enables users to input (and edit) triangulated models, so it is possible to minimize the "
        "distortion of the intermediate shapes.\"",
        "",
        "{{fig:" + name + "}}",
        "",
        "Area ratio = a triangle's blended area / its area in the rest (base view) drawing, over every triangle of "
        f"every part at the in-between views: the yaw x pitch grid at a {settings.grid_step:g} degree step, roll "
        f"sweeps at a {2 * settings.roll_step:g} degree step where key views have a roll, and the halfway view of "
        "every pair of key views, key views left out. A flipped triangle has a ratio <= 0; the key drawings' own "
        "range is given for reference (their ratios are what the artist drew).",
        "",
        "| sample | views x triangles | linear: min / mean area ratio | linear: flipped (views with a flip) | "
        "ARAP: min / mean | ARAP: flipped (views) | key drawings: min / max |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in usable:
        st = stats[s.name]
        lin_s, ar = st["linear"], st["arap"]
        lines.append(f"| `{s.name}` | {st['views']} x {st['triangles']} | {lin_s['min']:.3f} / {lin_s['mean']:.3f} | "
                     f"{lin_s['flipped']} ({lin_s['views_with_flip']}) | {ar['min']:.3f} / {ar['mean']:.3f} | "
                     f"{ar['flipped']} ({ar['views_with_flip']}) | {st['keys']['min']:.3f} / {st['keys']['max']:.3f} |")
    worse = [s.name for s in usable if stats[s.name]["linear"]["min"] < stats[s.name]["arap"]["min"] - 1e-9]
    lin_flips = sum(stats[s]["linear"]["flipped"] for s in stats)
    arap_flips = sum(stats[s]["arap"]["flipped"] for s in stats)
    lines += [
        "",
        f"- Linear blending shrinks some triangle further than ARAP in {len(worse)} of {len(usable)} samples; "
        f"it flips {lin_flips} triangle-views in all, ARAP {arap_flips}. "
        + ("*Matches the paper* where the key shapes turn between key views: linear blending cuts the corner of "
           "the rotation and shrinks the triangles; ARAP blends the angle and the stretch separately."
           if worse else "*Does not show the paper's effect on these samples:* no key shape turns enough between "
           "key views for linear blending to shrink triangles more than ARAP."),
        "- Both methods here start from the roll-compensated key shapes (our departure, below); without it linear "
        "blending of roll-only key views collapses (see the roll compensation figure).",
    ]
    return Section(title, "\n".join(lines) + "\n", {"stats": stats, "figure_samples": [x.name for x in shown]}, [name])


# --------------------------------------------------------------------------- 4. weight fields

@_styled
def weight_fields_section(sample, settings, out_dir, written):
    """Heat maps of every key view's eq. (3) weight over yaw and pitch, and the dominant key view."""
    title = "4. Weight fields of eq. (3)"
    if sample is None:
        return Section(title, "No sample has key views from two directions; section skipped.\n")
    model, keys = sample.model, sample.model.key_views
    K = len(keys)
    grid, yaws, pitches = _grid(settings.field_step)
    R = _views(grid)
    key_R = np.stack([k.rotation for k in keys])
    w = view_weights(R, key_R, model.alpha).reshape(len(yaws), len(pitches), K)
    wr = rivers_weights(R, key_R).reshape(len(yaws), len(pitches), K)
    dom, dom_r = w.argmax(axis=-1), wr.argmax(axis=-1)
    area = np.cos(np.radians(pitches))[None, :].repeat(len(yaws), axis=0)
    share = [float(area[dom == j].sum() / area.sum()) for j in range(K)]
    share_r = [float(area[dom_r == j].sum() / area.sum()) for j in range(K)]
    top = w.max(axis=-1)

    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    panels = K + 2
    cols = min(4, panels)
    rows = -(-panels // cols)
    fig = _new_figure(3.1 * cols, 1.95 * rows + 0.4)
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
                 f"{settings.field_step:g} degree samples", fontsize=9)
    name = f"fig4-weight-fields-{sample.name}.png"
    _save_figure(fig, out_dir, name, written)

    lines = [
        "> **Paper (section 4.2):** \"we employed the camera's rotational matrices ... and compute the weights based "
        "on the Frobenius distance between two rotational matrices of the current view and the j-th key view\", "
        "w_j = phi_j / sum_k phi_k, phi_j = ||R_cur - R_j||_F^alpha, alpha = -4. The paper shows no weight field; "
        "this figure is ours.",
        "",
        f"Sample `{sample.path.name}` ({K} key views, alpha = {model.alpha:g}).",
        "",
        "{{fig:" + name + "}}",
        "",
        "| key view | yaw, pitch, roll | share of the view sphere where it dominates, eq. (3) | same, Rivers et al. |",
        "| --- | --- | --- | --- |",
    ] + [f"| `{k.name}` | {k.yaw:.0f}, {k.pitch:.0f}, {k.roll:.0f} | {100 * share[j]:.1f} % | "
         f"{100 * share_r[j]:.1f} % |" for j, k in enumerate(keys)] + [
        "",
        f"- At every sampled view the largest weight is at least {top.min():.3f}: views far from every key view "
        "mix several; each key view has weight 1 at itself and the fields vary smoothly.",
        "- Rivers et al.'s weights are barycentric in the yaw/pitch plane: piecewise linear and blind to the roll; "
        "our implementation triangulates the plane without wrapping it, so yaw 180 and -180 are different places "
        "to it (hence the large regions of the key views nearest the seam). Eq. (3) wraps around and sees the roll "
        "(at pitch +-90 a change of yaw is a roll of the top or bottom view, so eq. (3) varies along those rows).",
    ]
    numbers = {"share": share, "share_rivers": share_r, "min_top": float(top.min())}
    return Section(title, "\n".join(lines) + "\n", numbers, [name])


# --------------------------------------------------------------------------- 5. Table 1

def machine():
    """CPU model, core count, OS and versions of the run."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 1
    return {"cpu": cpu, "cores": os.cpu_count() or 1, "usable_cores": usable,
            "os": f"{platform.system()} {platform.release()}", "python": platform.python_version()}


def _exporter():
    """The exporter's library call, if it has landed: ``export(model, path, step)`` -> report, or None."""
    try:
        from toon25d.exporter import BakeOptions, ExportOptions, GridOptions, export_model
    except ImportError:
        return None

    def export(model, path, step):
        options = ExportOptions(bake=BakeOptions(grid=GridOptions(step=step)))
        return export_model(model, path, options)

    return export


def _bench_available():
    import importlib.util

    from toon25d import main as cli_main

    return "toon25d.cmd_bench" in cli_main.COMMANDS and importlib.util.find_spec("toon25d.cmd_bench") is not None


MISSING = "n/a (component missing)"


def _bench(glb, quick):
    """The player's benchmark, ``toon25d bench FILE --json``: its JSON object, or a string saying why not."""
    cmd = [sys.executable, "-m", "toon25d", "bench", str(glb), "--json"]
    if quick:
        cmd += ["--bursts", "3", "--frames", "20"]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except (subprocess.TimeoutExpired, OSError) as e:
        return f"n/a (bench failed: {type(e).__name__})"
    if res.returncode != 0:
        last = (res.stderr.strip().splitlines() or [""])[-1][:80].replace("|", "/")
        return f"n/a (bench exit {res.returncode}: {last})" if last else f"n/a (bench exit {res.returncode})"
    try:
        data = json.loads(res.stdout)
    except ValueError:
        return "n/a (bench printed no JSON)"
    if not isinstance(data, dict) or not isinstance(data.get("fps"), (int, float)):
        return "n/a (bench JSON has no fps)"
    return data


def bake_and_bench(sample, settings, work_dir, export_fn, bench):
    """Bake time and GLB size from the exporter, FPS from the player's benchmark.

    Returns
    -------
    row : dict
        ``bake_s``, ``glb_bytes``, ``cells``, ``correctives``, ``error_pct``, ``fps``, ``fps_median``,
        ``update_us``: numbers, or strings saying why not; ``bench``: the benchmark's whole JSON or None.
    """
    row = {"bake_s": MISSING, "glb_bytes": MISSING, "cells": MISSING, "correctives": MISSING,
           "error_pct": MISSING, "fps": MISSING, "fps_median": MISSING, "update_us": MISSING, "bench": None}
    if export_fn is None:
        return row
    glb = Path(work_dir) / f"{sample.name}.glb"
    try:
        times = []
        for _ in range(settings.bake_repeats):
            t0 = time.perf_counter()
            report = export_fn(sample.model, glb, settings.bake_step)
            times.append(time.perf_counter() - t0)
        row["bake_s"] = min(times)
        row["glb_bytes"] = int(glb.stat().st_size)
        row["cells"] = int(getattr(report, "cells", 0)) or MISSING
        row["correctives"] = getattr(report, "correctives", MISSING)
        err = getattr(report, "max_error", None)
        row["error_pct"] = 100.0 * float(err) if err is not None else MISSING
    except Exception as e:  # the exporter is another component: say so in the table, do not fail
        reason = f"n/a (export failed: {type(e).__name__})"
        return {k: reason for k in row}
    if not bench:
        why = "n/a (skipped: --no-bench)" if bench is None else MISSING
        row.update(fps=why, fps_median=why, update_us=why)
        return row
    data = _bench(glb, settings.quick)
    if isinstance(data, str):
        row.update(fps=data, fps_median=data, update_us=data)
        return row
    row["bench"] = data
    row["fps"] = float(data["fps"])
    for key in ("fps_median", "update_us"):
        row[key] = float(data[key]) if isinstance(data.get(key), (int, float)) else "n/a"
    return row


def table_section(samples, skipped, settings, out_dir, bench=True):
    """Table 1 for our samples, next to the paper's."""
    title = "5. Table 1: model statistics"
    m = machine()
    export_fn = _exporter()
    # bench: True runs the benchmark if it exists; None marks it skipped on request.
    bench_arg = (True if _bench_available() else False) if bench else None
    rows = []
    with tempfile.TemporaryDirectory(prefix=".paper-bake.", dir=out_dir) as work:
        for s in samples:
            model = s.model
            row = {"name": s.name, "parts": len(model.parts), "keys": " + ".join(str(len(p.views)) for p in model.poses),
                   "poses": len(model.poses), "triangles": int(sum(len(p.triangles) for p in model.parts))}
            row.update(bake_and_bench(s, settings, work, export_fn, bench_arg))
            rows.append(row)

    def cell(v, fmt):
        return fmt(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)

    benched = [r["bench"] for r in rows if r.get("bench")]
    if benched:
        b0 = benched[0]
        size = "x".join(str(v) for v in b0.get("size", []))
        player = (f"FPS: the player's benchmark (`toon25d bench FILE --json`), offscreen at {size} on "
                  f"{b0.get('renderer', 'an unnamed renderer')}, each frame a new view of a turntable in smooth "
                  "mode (update, upload, draws), timed in bursts alternating with a static draw of the same "
                  "triangles: best burst / median burst; per-frame update: the view-to-part-values step alone. Load "
                  "average when the benchmark of each sample ran: " + ", ".join(
                      f"{r['name']} {r['bench']['load_average'][0]:.1f}" for r in rows
                      if r.get("bench") and r["bench"].get("load_average")) + ".")
    else:
        player = "FPS: the player's benchmark (`toon25d bench FILE --json`)."
    lines = [
        "> **Paper (Table 1):** parts, key views and FPS of its models on \"" + PAPER_MACHINE + "\"; "
        "every model runs at 60+ FPS.",
        "",
        "| paper model | figure | parts | key views | FPS |",
        "| --- | --- | --- | --- | --- |",
    ] + [f"| {a} | {b} | {c} | {d} | {e} |" for a, b, c, d, e in PAPER_TABLE_1] + [
        "",
        f"Ours, on this machine: **{m['cpu']}, {m['cores']} cores** ({m['usable_cores']} usable by this process), "
        f"{m['os']}, Python {m['python']}. Bake time and GLB size: the exporter's library call (`export_model`) on "
        f"its view grid at a {settings.bake_step:g} degree step (the roll axis is baked for models with rolled key "
        f"views), wall-clock time of the whole export, fastest of {settings.bake_repeats}; baked error: the "
        "exporter's worst vertex error against the exact solver over the grid. " + player,
        "",
        "| sample | parts | key views | poses | triangles | grid cells | bake time | GLB size | corrective targets "
        "| baked error | player FPS, best / median | per-frame update |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ] + [f"| `{r['name']}` | {r['parts']} | {r['keys']} | {r['poses']} | {r['triangles']} | {cell(r['cells'], str)} | "
         f"{cell(r['bake_s'], lambda v: f'{v:.2f} s')} | {cell(r['glb_bytes'], lambda v: f'{v / 1024:.1f} KiB')} | "
         f"{cell(r['correctives'], str)} | {cell(r['error_pct'], lambda v: _pct(v) + ' %')} | "
         + (f"{r['fps']:.0f} / {cell(r['fps_median'], lambda v: f'{v:.0f}')}" if isinstance(r["fps"], float)
            else str(r["fps"]))
         + f" | {cell(r['update_us'], lambda v: f'{v:.1f} us')} |" for r in rows]
    if skipped:
        lines += ["", "Skipped (not a valid model when the command ran): "
                  + "; ".join(f"`{n}`: {why}" for n, why in skipped) + "."]
    paper_names = {a.lower(): (c, d) for a, _, c, d, _ in PAPER_TABLE_1}
    same = [(r, paper_names[r["name"].lower()]) for r in rows if r["name"].lower() in paper_names]
    if same:
        lines += ["", "Models named as in the paper: " + "; ".join(
            f"`{r['name']}` has {r['parts']} parts and {r['keys']} key views (the paper's: {c} and {d})"
            for r, (c, d) in same) + "."]
    return Section(title, "\n".join(lines) + "\n", {"rows": rows, "machine": m})


# --------------------------------------------------------------------------- departures

@_styled
def roll_compensation_figure(ghost, settings, out_dir, written):
    """Linear blending of the raw roll-only key drawings vs roll-compensated linear vs ARAP."""
    if ghost is None:
        return None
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
    ratios = {"raw linear": _area_ratios(raw, rest, model), "linear": _area_ratios(lin.local_shapes, rest, model),
              "ARAP": _area_ratios(ours.local_shapes, rest, model)}
    stats = {k: {"min": float(v.min()), "flipped": int((v <= 0).sum())} for k, v in ratios.items()}
    show = [float(GHOST_ROLL), 270.0]
    idx = [int(np.argmin(np.abs(rolls - r))) for r in show]
    fig = _new_figure(7.4, 5.2)
    axes = fig.subplots(2, 3, squeeze=False)
    placed_raw = [[ours.anchors[n, i] + raw[i][n] for i in range(len(model.parts))] for n in idx]
    frame = frame_for(placed_raw + [[s[n] for s in ours.shapes] for n in idx])
    for r, n in enumerate(idx):
        panels = [("linear, as drawn", placed_raw[r]), ("linear, roll-compensated", [s[n] for s in lin.shapes]),
                  ("ARAP, roll-compensated (ours)", [s[n] for s in ours.shapes])]
        for c, (label, shapes) in enumerate(panels):
            draw_character(axes[r, c], model, shapes, ours.colors[n], ours.depths[n], frame, settings,
                           title=f"{label}\nroll {rolls[n]:.0f}")
    fig.suptitle(f"{model.name}: blending key views that differ only by roll (eq. (3) weights)", fontsize=9)
    name = "fig6-roll-compensation-ghost.png"
    _save_figure(fig, out_dir, name, written)
    return name, stats, len(rolls)


def _correctives_paragraph(sections):
    """The exporter's corrective morph targets, with this run's numbers where the exporter ran."""
    try:
        from toon25d.exporter import MorphBasisOptions

        mb = MorphBasisOptions()
        limits = (f"every vertex at every cell within {100 * mb.tolerance:g} % of the model height of the exact "
                  f"solver, at most {mb.max_correctives} per part")
    except ImportError:
        limits = "a tolerance on every vertex at every cell, with a cap"
    text = ("**Corrective morph targets (exporter).** The paper solves eq. (5) for every frame; we bake. Each part's "
            "node turns by the cell's rigid turn of the part (the area-weighted mean angle of its ARAP maps, which eq. "
            "(5) blends linearly in the view weights), and its mesh gets one morph target per key view (the key shape "
            "turned back by its own turn, minus the rest shape, roll-compensated), then corrective targets from a "
            "principal component analysis of what the key-view targets cannot reproduce of the exact ARAP shapes over "
            f"the whole view grid, as few as meet the tolerance ({limits}). A cell's key-view weights are eq. (3)'s "
            "view weights themselves, and each corrective is scaled and offset so that its weights span [0, 1]: every "
            "weight of every cell lies in [0, 1], the range Blender and Unity allow. The player shows the exact "
            "solver's result up to that tolerance, never the solver itself.")
    table = next((sec for sec in sections if sec.title.startswith("5.")), None)
    rows = [] if table is None else [r for r in table.numbers.get("rows", [])
                                     if isinstance(r.get("error_pct"), float) and isinstance(r.get("correctives"), int)]
    if rows:
        worst = max(rows, key=lambda r: r["error_pct"])
        text += (" In this run the samples needed " + ", ".join(f"{r['correctives']} (`{r['name']}`)" for r in rows)
                 + f" corrective targets in all parts together, and the worst baked vertex is {_pct(worst['error_pct'])} "
                 f"% of the height from the exact solver (`{worst['name']}`; Table 1).")
    return text


def _inplane_roll_paragraph(samples, settings, rolls=(30.0, 90.0)):
    """How far the runtime's in-plane roll (roll-0 cells turned) is from eq. (3) at the rolled view."""
    flat = [s for s in samples if not any(abs(v.roll) > 1e-9 for p in s.model.poses for v in p.views)]
    text = ("**Roll in the baked files.** Eq. (3) sees the roll: rolling the camera changes the weights, so the "
            "rolled view is not the roll-0 view turned. A file baked without a roll axis (models whose key views "
            "all have roll 0) plays the roll as an in-plane turn of the whole character, an approximation of the "
            "paper's method (eq. 3 would change the weights with the roll); models with rolled key views (the ghost) get a roll axis.")
    if not flat:
        return text
    step = settings.grid_step * 3
    grid, _, _ = _grid(step)
    parts, worst = [], None
    for s in flat:
        base = s.solver.evaluate(_views(grid))
        per_roll = []
        for r in rolls:
            rolled = grid.copy()
            rolled[:, 2] = r
            exact = s.solver.evaluate(_views(rolled))
            c, si = np.cos(np.radians(r)), np.sin(np.radians(r))
            turn = np.array([[c, -si], [si, c]])
            e = np.max([np.abs(exact.shapes[i] - base.shapes[i] @ turn.T).max(axis=(1, 2))
                        for i in range(len(s.model.parts))], axis=0) * 100 / _height(s.model)  # (N,)
            n = int(np.argmax(e))
            per_roll.append(float(e[n]))
            if worst is None or e[n] > worst["pct"]:
                j = int(np.argmax(exact.weights[n, :len(s.model.key_views)]))
                key = s.model.key_views[j]
                cos = (np.trace(key.rotation.T @ exact.rotations[n]) - 1.0) / 2.0
                worst = {"pct": float(e[n]), "sample": s.name, "view": rolled[n], "key": key.name,
                         "angle": float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))),
                         "w_exact": float(exact.weights[n, j]), "w_base": float(base.weights[n, j])}
        parts.append(f"`{s.name}` " + " / ".join(_pct(w) for w in per_roll))
    text += (f" Worst vertex distance between the two over a {step:g} degree yaw x pitch grid, at roll "
             f"{' / '.join(f'{r:g}' for r in rolls)}, in % of the height: " + "; ".join(parts) + ".")
    if worst is not None:
        text += (f" The worst, {_pct(worst['pct'])} % (`{worst['sample']}` at "
                 f"{_view_label(*worst['view'])}), is {worst['angle']:.0f} degrees from its `{worst['key']}` key view: "
                 f"eq. (3) gives that key view weight {worst['w_exact']:.3f} there, while the roll-0 cell that the "
                 f"in-plane mode turns gives it {worst['w_base']:.3f}. Near a top or bottom key view a roll is "
                 "almost a yaw, so approached with a roll such a key drawing comes back with eq. (3) but not with "
                 "the in-plane mode; away from key views the in-plane mode is what a real 3D object would do (only "
                 "turn), and eq. (3) also changes the drawing.")
    return text


POLE_VIEWS = ((90.0, 89.0, 0.0), (0.0, 89.0, 90.0))


def _pole_paragraph(samples):
    """Roll compensation turns by the Euler roll, which is singular at pitch +-90: measure two nearby views."""
    R1, R2 = _views(POLE_VIEWS)
    apart = float(np.degrees(np.arccos(np.clip((np.trace(R1.T @ R2) - 1.0) / 2.0, -1.0, 1.0))))
    rows = []
    for s in samples:
        sol = s.solver.evaluate(np.stack([R1, R2]))
        h = _height(s.model)
        shape = max(float(np.abs(sh[0] - sh[1]).max()) for sh in sol.shapes) * 100 / h
        anchor = float(np.abs(sol.anchors[0] - sol.anchors[1]).max()) * 100 / h
        rows.append((s.name, shape, anchor, float(np.abs(sol.weights[0] - sol.weights[1]).max()),
                     tuple(float(r) for r in sol.rolls)))
    worst = max(rows, key=lambda r: r[1])
    jump = worst[1] > 1.0
    text = (f"**Roll compensation near the poles.** The views {_view_label(*POLE_VIEWS[0])} and "
            f"{_view_label(*POLE_VIEWS[1])} are {apart:.2f} degrees apart; their weights differ by at most "
            f"{max(r[3] for r in rows):.4f} and their anchors by at most {_pct(max(r[2] for r in rows))} % of the "
            f"height, but the turn applied to the blended shapes is the Euler roll, {worst[4][0]:g} and "
            f"{worst[4][1]:g} degrees, so their shapes differ by " + ", ".join(f"{_pct(r[1])} % (`{r[0]}`)" for r in rows)
            + ". ")
    if jump:
        text += ("Near pitch +-90 the split of a rotation into yaw and roll is arbitrary, so the shapes jump "
                 "while everything else is continuous: an open issue of our roll compensation (the paper's eq. (5) "
                 "has no roll term; its shapes turn only through the weights), reported for a fix in core. It affects "
                 "the views near pitch +-90, in the exact solver and in the baked files, which use the same split.")
    else:
        text += "The turn is continuous there: roll compensation has no pole problem."
    return text


def departures_section(samples, ghost, sections, settings, out_dir, written):
    """Where we depart from the paper, with the evidence we can compute."""
    title = "6. Where we depart from the paper"
    lines = []
    rc = roll_compensation_figure(ghost, settings, out_dir, written)
    figures = []
    if rc is not None:
        name, stats, n = rc
        figures.append(name)
        lines += [
            "**Roll compensation.** Each key shape is turned by minus its key view's roll about its anchor before the "
            "blend, and the blended shape is turned by the current roll. Key views that differ only by roll (the "
            "ghost) then blend without the 180 degree ambiguity of polar angles, and for given weights a turn of the "
            "camera about its viewing axis turns the blended shapes exactly (the weights of eq. (3) still change "
            "with the roll: see *Roll in the baked files*). "
            f"Over a full turn of roll ({n} views) of `{ghost.name}`, the smallest area ratio (blended / rest) is "
            f"{stats['raw linear']['min']:.3f} for linear blending of the drawings as drawn "
            f"({stats['raw linear']['flipped']} flipped triangle-views), {stats['linear']['min']:.3f} for linear "
            f"blending after roll compensation ({stats['linear']['flipped']} flipped) and {stats['ARAP']['min']:.3f} "
            f"for ours ({stats['ARAP']['flipped']} flipped). The paper does not say how it handles roll in eq. (5).",
            "",
            "{{fig:" + name + "}}",
            "",
        ]
    lines += [_pole_paragraph(samples), ""]
    # Key-view exactness of eq. (5) as we read it, over every sample.
    worst, where = 0.0, None
    for s in samples:
        for pose in s.model.poses:
            R = np.stack([v.rotation for v in pose.views])
            sol = s.solver.evaluate(R, time=pose.time)
            for j, v in enumerate(pose.views):
                e = max(float(np.abs(sol.shapes[i][j] - v.shapes[i]).max()) for i in range(len(s.model.parts)))
                e = 100 * e / _height(s.model)
                if e >= worst:
                    worst, where = e, f"`{s.name}` `{v.name}`"
    lines += [
        "**Eq. (5)'s blend.** The paper prints A_f = sum_j R_f^j(w_j) exp[w_j log S_f^j(w_j)], which leaves open "
        "where the sum goes. We read it as Kaji's local map with Baxter's n-way blend, "
        "A_f = R(sum_j w_j theta_fj) expm(sum_j w_j logm S_fj), with the angles unwrapped over the mesh so that "
        "neighbours differ by less than pi, and the base view contributing theta = 0, log S = 0. The global step is "
        "area weighted. " + ("At every key view of every sample the key drawing comes back" if worst < 1e-6 else
                             "*Not every key drawing comes back at its key view*")
        + f": worst vertex error {_pct(worst)} % of the model height" + (f" ({where})." if where else "."),
        "",
    ]
    multi = []
    for s in samples:
        for p in s.model.parts:
            _, count = vertex_components(len(p.vertices), p.triangles)
            if count > 1:
                multi.append(f"`{s.name}.{p.name}` ({count} pieces)")
    lines += [
        "**Disconnected parts.** The ARAP global step leaves each connected piece of a part free to translate; we "
        "place each piece's vertex mean at the weighted mean of its key-view means (exact at key views). The paper "
        "assumes connected parts. Parts with several pieces in our samples: "
        + (", ".join(multi) if multi else "none") + ".",
        "",
        _correctives_paragraph(sections),
        "",
        "**Anchor distortion lifted with z = 0.** Eq. (4) adds (R_cur R_j^-1) d_j with a 2D d_j; we lift d_j to 3D "
        "with z = 0 in key view j's camera frame. Eq. (1) is solved as a minimum-norm least-squares problem, so "
        "directions no key view observes (a single key view, or roll-only key views) get depth 0, as the paper "
        "says for |K| = 1.",
        "",
        "**Depth.** The paper's depth is l = (R_cur v)_z. Ours adds a per-part `depth_bias`, and a part that gives "
        "per-view depths (the ghost: its 3D anchors all have depth 0) gets sum_j w_j depth_j instead, which the "
        "paper mentions (\"if the user sets the depth values ... the system can similarly blend them\").",
        "",
        "**Eq. (3) at a key view.** phi_j is infinite at R = R_j; within ||R - R_j||_F < 1e-6 the weights are one-hot.",
        "",
        _inplane_roll_paragraph(samples, settings),
        "",
        "**Comparison methods.** Rivers et al.'s weights are barycentric in a Delaunay triangulation of the key "
        "views' (yaw, pitch); outside it we use the nearest point of its edges, and coincident key views give all "
        "their weight to the first (the paper: they cannot be computed). Rademacher's are barycentric on the convex "
        "hull of the key camera directions (flat key sets: in their plane). Koyama et al.'s are angle^alpha between "
        "view directions, shared equally between key views whose directions coincide. These are our readings of "
        "the cited methods, not their code.",
        "",
        "**Poses over time.** Between two poses we blend the solved results (anchors, depths, shapes, colors) "
        "linearly; the paper interpolates the 2.5D models' components (3D anchors, distortions and shapes). For "
        "anchors this is the same; for ARAP shapes it is a linear blend of two ARAP results.",
        "",
        "**Limited-style camera.** The paper snaps \"XYZ-angles\"; we snap our yaw, pitch and roll "
        "(R = Rz(roll) Rx(pitch) Ry(yaw)) to multiples of 10 degrees.",
        "",
        "**FPS.** The paper's 60+ FPS is its prototype on a laptop GPU. Ours is the GLB player, which never runs the "
        "solver, measured offscreen on this machine (Table 1).",
    ]
    return Section(title, "\n".join(lines) + "\n", {"worst_key_error_pct": worst, "multi_piece_parts": multi}, figures)


# --------------------------------------------------------------------------- the report

def _versions():
    import PIL
    import scipy

    import toon25d

    mpl = _matplotlib()
    return {"toon25d": getattr(toon25d, "__version__", "?"), "numpy": np.__version__, "scipy": scipy.__version__,
            "matplotlib": mpl.__version__, "Pillow": PIL.__version__}


def render_report(sections, report_path, out_dir, command, settings):
    """The Markdown report, figure links relative to where it is written."""
    rel = os.path.relpath(Path(out_dir).resolve(), Path(report_path).resolve().parent)

    def link(match):
        target = match.group(1) if rel == "." else f"{rel}/{match.group(1)}".replace(os.sep, "/")
        return f"![{match.group(1)}]({target})"

    v = _versions()
    head = [
        "# Reproducing the paper's comparisons",
        "",
        "Fukusato & Maejima, *View-Dependent Formulation of 2.5D Cartoon Models*: its comparisons (section 5) and "
        "statistics (Table 1), on our samples. Every figure and every number on this page is made by one command:",
        "",
        "```sh",
        command,
        "```",
        "",
        f"Run: {'quick (coarse grids; not the committed report)' if settings.quick else 'full'}; "
        + ", ".join(f"{k} {val}" for k, val in v.items()) + ". Quotes marked **Paper** are the paper's claims; "
        "everything else is measured by this run. Lengths are in % of the model's base-view height.",
        "",
        "Contents: " + "; ".join(f"[{s.title}](#{_anchor(s.title)})" for s in sections) + ".",
        "",
    ]
    body = []
    for s in sections:
        body += [f"## {s.title}", "", re.sub(r"\{\{fig:([^}]+)\}\}", link, s.markdown)]
    return "\n".join(head + body).rstrip() + "\n"


def _anchor(title):
    t = re.sub(r"[^\w\- ]", "", title.lower()).strip()
    return t.replace(" ", "-")


def _progress(message):
    print(f"toon25d paper: {message}", file=sys.stderr, flush=True)


def write_paper_reproduction(out_dir, samples_dir="samples", report_copies=(), quick=False, bench=True,
                             command=None, progress=_progress):
    """Regenerate the paper's figures and the report.

    Parameters
    ----------
    out_dir : path
        Folder for the PNG figures and ``paper-reproduction.md`` (created if missing).
    samples_dir : path
        Folder of ``*.toon.json`` samples.
    report_copies : iterable of paths
        Further places to write the report, figure links adjusted.
    quick : bool
        Coarse grids and small figures.
    bench : bool
        Run the player's benchmark for Table 1's FPS (if it exists).
    command : str, optional
        The command line shown at the top of the report.
    progress : callable(str)
        Called once per figure.

    Returns
    -------
    result : dict
        ``report`` (path), ``copies``, ``figures`` (file names), ``sections`` (list of Section).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    settings = PaperSettings.make(quick)
    t0 = time.perf_counter()
    samples, skipped = load_samples(samples_dir)
    if not samples:
        raise ValueError(f"no readable *.toon.json samples in {samples_dir}")
    progress(f"{len(samples)} samples read ({', '.join(s.name for s in samples)})"
             + (f"; skipped {', '.join(n for n, _ in skipped)}" if skipped else ""))
    ghost = pick_ghost(samples)
    anchor_sample = pick_anchor_sample(samples)
    field_sample = pick_field_sample(samples, anchor_sample)
    written = []
    steps = [
        ("weights", lambda: weights_section(ghost, settings, out_dir, written)),
        ("anchors at key views", lambda: anchor_key_views_section(anchor_sample, settings, out_dir, written)),
        ("anchors at oblique views", lambda: anchor_oblique_section(anchor_sample, settings, out_dir, written)),
        ("shapes", lambda: shapes_section(samples, settings, out_dir, written)),
        ("weight fields", lambda: weight_fields_section(field_sample, settings, out_dir, written)),
        ("table 1", lambda: table_section(samples, skipped, settings, out_dir, bench)),
    ]
    sections = []
    for n, (label, step) in enumerate(steps, 1):
        t = time.perf_counter()
        section = step()
        sections.append(section)
        progress(f"[{n}/{len(steps) + 1}] {label}: {', '.join(section.figures) or 'no figure'} "
                 f"({time.perf_counter() - t:.1f} s)")
    t = time.perf_counter()
    sections.append(departures_section(samples, ghost, sections, settings, out_dir, written))
    progress(f"[{len(steps) + 1}/{len(steps) + 1}] departures: {', '.join(sections[-1].figures) or 'no figure'} "
             f"({time.perf_counter() - t:.1f} s)")
    if command is None:
        command = f"toon25d paper {out_dir}"
    report = out_dir / REPORT_NAME
    paths = [report] + [Path(p) for p in report_copies]
    for p in paths:
        p.parent.mkdir(parents=True, exist_ok=True)
        _write_atomically(p, render_report(sections, p, out_dir, command, settings).encode("utf-8"))
    # Figures of earlier runs that this run did not make (a sample renamed, say) would linger.
    for old in sorted(out_dir.glob("fig*.png")):
        if old.name not in written:
            old.unlink()
            progress(f"removed {old.name} (not made by this run)")
    progress(f"wrote {len(written)} figures and {', '.join(str(p) for p in paths)} "
             f"({time.perf_counter() - t0:.1f} s)")
    return {"report": report, "copies": paths[1:], "figures": written, "sections": sections}
