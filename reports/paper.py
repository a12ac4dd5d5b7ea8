"""The paper's comparisons and statistics, regenerated: figures (PNG) and a Markdown report.

`write_paper_reproduction(out_dir, samples_dir)` reads the sample models, runs every section of the report
(`weights`, `anchors_key_views`, `anchors_oblique`, `shapes`, `weight_fields`, `table1`, `departures`: each
measures its numbers, draws its figures from them into `out_dir` and writes its Markdown from them), and
writes ``paper-reproduction.md`` next to the figures (and, if asked, copies elsewhere with their figure
links adjusted). Every number in the report is measured by the run; the only numbers typed in are the
paper's own, quoted as what the paper claims.
"""
import os
import re
import sys
import time
from pathlib import Path
from typing import Callable, Iterable, Optional, Sequence

import matplotlib
import numpy as np
import PIL
import scipy

import toon25d
from toon25d.runtime.atomic_files import write_atomic

from . import anchors_key_views, anchors_oblique, departures, shapes, table1, weight_fields, weights
from .samples import load_samples, pick_anchor_sample, pick_field_sample, pick_ghost
from .section import Section
from .settings import PaperSettings

REPORT_NAME = "paper-reproduction.md"


def _versions():
    return {"toon25d": getattr(toon25d, "__version__", "?"), "numpy": np.__version__, "scipy": scipy.__version__,
            "matplotlib": matplotlib.__version__, "Pillow": PIL.__version__}


def _anchor(title):
    """The Markdown heading anchor of a section title."""
    t = re.sub(r"[^\w\- ]", "", title.lower()).strip()
    return t.replace(" ", "-")


def render_report(sections: Sequence[Section], report_path: str | Path, out_dir: str | Path, command: str,
                  settings: PaperSettings) -> str:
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


def _numbers_of(sections, title):
    return next(s.numbers for s in sections if s.title == title)


def _progress(message):
    print(f"toon25d paper: {message}", file=sys.stderr, flush=True)


def write_paper_reproduction(out_dir: str | Path, samples_dir: str | Path = "samples",
                             report_copies: Iterable[str | Path] = (), quick: bool = False, bench: bool = True,
                             command: Optional[str] = None, progress: Callable[[str], None] = _progress) -> dict:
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
        Run the player's benchmark for Table 1's FPS.
    command : str, optional
        The command line shown at the top of the report.
    progress : callable(str)
        Called once per section.

    Returns
    -------
    result : dict
        ``report`` (path), ``copies``, ``figures`` (file names), ``sections`` (list of Section, each with its
        numbers).

    Raises
    ------
    ValueError
        No readable sample in `samples_dir`.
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
    sections = []
    steps = [
        ("weights", lambda: weights.section(ghost, settings, out_dir)),
        ("anchors at key views", lambda: anchors_key_views.section(anchor_sample, settings, out_dir)),
        ("anchors at oblique views", lambda: anchors_oblique.section(anchor_sample, settings, out_dir)),
        ("shapes", lambda: shapes.section(samples, settings, out_dir)),
        ("weight fields", lambda: weight_fields.section(field_sample, settings, out_dir)),
        ("table 1", lambda: table1.section(samples, skipped, settings, out_dir, bench)),
        ("departures", lambda: departures.section(samples, ghost, _numbers_of(sections, table1.TITLE), settings,
                                                  out_dir)),
    ]
    for n, (label, step) in enumerate(steps, 1):
        t = time.perf_counter()
        sections.append(step())
        progress(f"[{n}/{len(steps)}] {label}: {', '.join(sections[-1].figures) or 'no figure'} "
                 f"({time.perf_counter() - t:.1f} s)")
    written = [name for s in sections for name in s.figures]
    if command is None:
        command = f"toon25d paper {out_dir}"
    report = out_dir / REPORT_NAME
    paths = [report] + [Path(p) for p in report_copies]
    for p in paths:
        p.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(p, render_report(sections, p, out_dir, command, settings).encode("utf-8"))
    # Figures of earlier runs that this run did not make (a sample renamed, say) would linger.
    for old in sorted(out_dir.glob("fig*.png")):
        if old.name not in written:
            old.unlink()
            progress(f"removed {old.name} (not made by this run)")
    progress(f"wrote {len(written)} figures and {', '.join(str(p) for p in paths)} "
             f"({time.perf_counter() - t0:.1f} s)")
    return {"report": report, "copies": paths[1:], "figures": written, "sections": sections}
