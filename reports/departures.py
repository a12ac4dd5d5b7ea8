"""Section 6: where we depart from the paper, with the evidence we can compute.

Measured here: whether every key drawing comes back at its key view (eq. 5 as we read it), which parts
have several disconnected pieces, and, from Table 1's bake, how many corrective morph targets the exporter
needed and how far its worst baked vertex is; the roll paragraphs come from `roll`. The rest of the
section states readings and choices (anchor distortion in 3D, depth, the comparison methods, poses over
time, the limited-style camera, FPS) that have no number to measure.
"""
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from toon25d.core import vertex_components
from toon25d.exporter import MorphBasisOptions

from . import roll
from .samples import Sample, height
from .section import Section
from .settings import PaperSettings
from .table1 import TableNumbers
from .text import pct

TITLE = "6. Where we depart from the paper"


@dataclass
class DepartureNumbers:
    """What section 6 measures.

    Attributes
    ----------
    roll_compensation : roll.RollCompensationNumbers or None
        None when no sample has roll-only key views.
    poles : roll.PoleNumbers
    inplane : roll.InplaneRollNumbers or None
    worst_key_error_pct : float
        Worst vertex error at any key view of any pose of any sample, % of the height; `worst_key_view` says
        where (None if no sample).
    worst_key_view : str or None
    multi_piece_parts : list of (str, str, int)
        Sample, part, number of connected pieces, for every part with more than one.
    correctives : list of dict
        Table 1's rows where the exporter ran: ``name``, ``correctives``, ``error_pct``.
    """

    roll_compensation: Optional[roll.RollCompensationNumbers]
    poles: roll.PoleNumbers
    inplane: Optional[roll.InplaneRollNumbers]
    worst_key_error_pct: float
    worst_key_view: Optional[str]
    multi_piece_parts: list
    correctives: list


def key_view_errors(samples: Sequence[Sample]) -> tuple[float, Optional[str]]:
    """The worst vertex error at any key view, % of the height, and where (`sample` `view`)."""
    worst, where = 0.0, None
    for s in samples:
        for pose in s.model.poses:
            R = np.stack([v.rotation for v in pose.views])
            sol = s.solver.evaluate(R, time=pose.time)
            for j, v in enumerate(pose.views):
                e = max(float(np.abs(sol.shapes[i][j] - v.shapes[i]).max()) for i in range(len(s.model.parts)))
                e = 100 * e / height(s.model)
                if e >= worst:
                    worst, where = e, f"`{s.name}` `{v.name}`"
    return worst, where


def multi_piece_parts(samples: Sequence[Sample]) -> list[tuple[str, str, int]]:
    """(sample, part, pieces) of every part made of several connected pieces."""
    out = []
    for s in samples:
        for p in s.model.parts:
            _, count = vertex_components(len(p.vertices), p.triangles)
            if count > 1:
                out.append((s.name, p.name, count))
    return out


def numbers(samples: Sequence[Sample], ghost: Optional[Sample], table: TableNumbers,
            settings: PaperSettings) -> DepartureNumbers:
    """Every measured departure; `table` is Table 1's numbers (for the correctives)."""
    rc = roll.compensation_numbers(ghost, settings) if ghost is not None else None
    poles = roll.pole_numbers(samples)
    worst, where = key_view_errors(samples)
    multi = multi_piece_parts(samples)
    correctives = [{"name": r["name"], "correctives": r["correctives"], "error_pct": r["error_pct"]}
                   for r in table.rows
                   if isinstance(r.get("error_pct"), float) and isinstance(r.get("correctives"), int)]
    inplane = roll.inplane_numbers(samples, settings)
    return DepartureNumbers(rc, poles, inplane, worst, where, multi, correctives)


def _correctives_paragraph(n):
    """The exporter's corrective morph targets, with this run's numbers."""
    mb = MorphBasisOptions()
    limits = (f"every vertex at every cell within {100 * mb.tolerance:g} % of the model height of the exact "
              f"solver, at most {mb.max_correctives} per part")
    text = ("**Corrective morph targets (exporter).** The paper solves eq. (5) for every frame; we bake. Each part's "
            "node turns by the cell's rigid turn of the part (the area-weighted mean angle of its ARAP maps, which eq. "
            "(5) blends linearly in the view weights), and its mesh gets one morph target per key view (the key shape "
            "turned back by its own turn, minus the rest shape, roll-compensated), then corrective targets from a "
            "principal component analysis of what the key-view targets cannot reproduce of the exact ARAP shapes over "
            f"the whole view grid, as few as meet the tolerance ({limits}). A cell's key-view weights are eq. (3)'s "
            "view weights themselves, and each corrective is scaled and offset so that its weights span [0, 1]: every "
            "weight of every cell lies in [0, 1], the range Blender and Unity allow. The player shows the exact "
            "solver's result up to that tolerance, never the solver itself.")
    rows = n.correctives
    if rows:
        worst = max(rows, key=lambda r: r["error_pct"])
        text += (" In this run the samples needed " + ", ".join(f"{r['correctives']} (`{r['name']}`)" for r in rows)
                 + " corrective targets in all parts together, and the worst baked vertex is "
                 f"{pct(worst['error_pct'])} % of the height from the exact solver (`{worst['name']}`; Table 1).")
    return text


def prose(n: DepartureNumbers) -> str:
    """The section's Markdown."""
    lines = []
    if n.roll_compensation is not None:
        lines += roll.compensation_prose(n.roll_compensation)
    lines += [roll.pole_prose(n.poles), ""]
    worst, where = n.worst_key_error_pct, n.worst_key_view
    multi = [f"`{s}.{p}` ({count} pieces)" for s, p, count in n.multi_piece_parts]
    lines += [
        "**Eq. (5)'s blend.** The paper prints A_f = sum_j R_f^j(w_j) exp[w_j log S_f^j(w_j)], which leaves open "
        "where the sum goes. We read it as Kaji's local map with Baxter's n-way blend, "
        "A_f = R(sum_j w_j theta_fj) expm(sum_j w_j logm S_fj), with the angles unwrapped over the mesh so that "
        "neighbours differ by less than pi, and the base view contributing theta = 0, log S = 0. The global step is "
        "area weighted. " + ("At every key view of every sample the key drawing comes back" if worst < 1e-6 else
                             "*Not every key drawing comes back at its key view*")
        + f": worst vertex error {pct(worst)} % of the model height" + (f" ({where})." if where else "."),
        "",
        "**Disconnected parts.** The ARAP global step leaves each connected piece of a part free to translate; we "
        "place each piece's vertex mean at the weighted mean of its key-view means (exact at key views). The paper "
        "assumes connected parts. Parts with several pieces in our samples: "
        + (", ".join(multi) if multi else "none") + ".",
        "",
        _correctives_paragraph(n),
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
        "**Colors, eq. (7).** The paper blends every color, alpha included, over every key view, so a part "
        "hidden in one view (alpha 0) fades out across the views between and shows through the parts in front "
        "of it. We show a part where the key views that draw it hold at least half the weight, in the "
        "weight-normalized blend of those views' colors only, and hide it elsewhere: a part drawn opaque is "
        "never see-through, a translucent one keeps its drawn alpha, and the key views are unchanged. "
        "`SolveOptions(visibility=\"fade\")` is eq. (7) as written.",
        "",
        "**Eq. (3) at a key view.** phi_j is infinite at R = R_j; within ||R - R_j||_F < 1e-6 the weights are one-hot.",
        "",
        roll.inplane_prose(n.inplane),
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
    return "\n".join(lines) + "\n"


def section(samples: Sequence[Sample], ghost: Optional[Sample], table: TableNumbers, settings: PaperSettings,
            out_dir: str | Path) -> Section:
    """Section 6 of the report; its one figure is the roll compensation's (when a sample has roll-only key views)."""
    n = numbers(samples, ghost, table, settings)
    figures = ([roll.compensation_figure(n.roll_compensation, settings, out_dir)]
               if n.roll_compensation is not None else [])
    return Section(TITLE, prose(n), n, figures)
