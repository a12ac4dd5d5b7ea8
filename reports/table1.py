"""Section 5: the paper's Table 1 for our samples, next to the paper's.

For every sample: parts, key views, poses and triangles; the exporter's bake (`export_model` on its view
grid: wall-clock time, GLB size, grid cells, corrective morph targets, the worst baked vertex against the
exact solver); and the player's benchmark of the exported file (``toon25d bench FILE --json``, run as a
subprocess: best and median FPS, the per-frame update). The machine the numbers come from is part of the
numbers.
"""
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from toon25d.core import Model
from toon25d.exporter import BakeOptions, ExportOptions, ExportReport, GridOptions, export_model

from .samples import Sample
from .section import Section
from .settings import PaperSettings
from .text import pct

TITLE = "5. Table 1: model statistics"
NO_BENCH = "n/a (skipped: --no-bench)"

# What the paper prints, quoted as its claims (never our results).
PAPER_TABLE_1 = [  # (model, figure, parts, key views, FPS)
    ("Dog", "teaser", 17, "8", "60+"), ("Cat", "results", 18, "4", "60+"), ("Girl", "results", 22, "4", "60+"),
    ("Panda", "3D vs 2.5D", 9, "3", "60+"), ("Bear", "2D vs 2.5D", 9, "4", "60+"),
    ("Boy", "failure", 11, "2", "60+"), ("Ghost", "weights", 6, "3", "60+"),
    ("Walking Cycle", "animation", 11, "2 + 2", "60+"), ("Raccoon Dog", "multilayer", 26, "4", "60+"),
    ("Alien", "multilayer", 26, "4", "60+"), ("Geracho", "multilayer", 27, "3", "60+"),
]
PAPER_MACHINE = "Intel Core i7-5500U CPU @ 2.40GHz, 8 GB RAM, Windows 10 laptop, OpenGL/GLSL"


@dataclass
class TableNumbers:
    """What section 5 measures.

    Attributes
    ----------
    rows : list of dict
        Per sample: ``name``, ``parts``, ``keys`` (``"2 + 2"`` for two poses), ``poses``, ``triangles``, then
        what `bake_and_bench` measured.
    machine : dict
        See `machine`.
    skipped : list of (str, str)
        Sample files that could not be read, and why.
    bake_step : float
    bake_repeats : int
    """

    rows: list
    machine: dict
    skipped: list
    bake_step: float
    bake_repeats: int


def machine() -> dict:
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


def export(model: Model, path: str | Path, step: float) -> ExportReport:
    """The exporter's library call on a grid at `step` degrees: its `ExportReport`."""
    return export_model(model, path, ExportOptions(bake=BakeOptions(grid=GridOptions(step=step))))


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


def bake_and_bench(sample: Sample, settings: PaperSettings, work_dir: str | Path, bench: bool) -> dict:
    """Bake time and GLB size from the exporter, FPS from the player's benchmark.

    Returns
    -------
    row : dict
        ``bake_s``, ``glb_bytes``, ``cells``, ``correctives``, ``error_pct``, ``fps``, ``fps_median``,
        ``update_us``: numbers, or strings saying why not (the benchmark skipped or failed, the export
        failed); ``bench``: the benchmark's whole JSON or None.
    """
    row = {"bench": None}
    glb = Path(work_dir) / f"{sample.name}.glb"
    try:
        times = []
        for _ in range(settings.bake_repeats):
            t0 = time.perf_counter()
            report = export(sample.model, glb, settings.bake_step)
            times.append(time.perf_counter() - t0)
    except Exception as e:  # noqa: BLE001  a sample the exporter cannot bake: say so in its row, do not lose the others
        reason = f"n/a (export failed: {type(e).__name__})"
        row.update({k: reason for k in ("bake_s", "glb_bytes", "cells", "correctives", "error_pct", "fps",
                                        "fps_median", "update_us")})
        return row
    row.update(bake_s=min(times), glb_bytes=int(glb.stat().st_size), cells=int(report.cells),
               correctives=report.correctives, error_pct=100.0 * float(report.max_error))
    if not bench:
        row.update(fps=NO_BENCH, fps_median=NO_BENCH, update_us=NO_BENCH)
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


def numbers(samples: Sequence[Sample], skipped: Sequence[tuple[str, str]], settings: PaperSettings,
            work_dir: str | Path, bench: bool = True) -> TableNumbers:
    """Every sample's row (its files are baked into a temporary folder inside `work_dir`)."""
    rows = []
    with tempfile.TemporaryDirectory(prefix=".paper-bake.", dir=work_dir) as work:
        for s in samples:
            model = s.model
            row = {"name": s.name, "parts": len(model.parts),
                   "keys": " + ".join(str(len(p.views)) for p in model.poses), "poses": len(model.poses),
                   "triangles": int(sum(len(p.triangles) for p in model.parts))}
            row.update(bake_and_bench(s, settings, work, bench))
            rows.append(row)
    return TableNumbers(rows, machine(), list(skipped), settings.bake_step, settings.bake_repeats)


def prose(n: TableNumbers) -> str:
    """The section's Markdown: the paper's table, the machine, our table."""
    m = n.machine
    rows = n.rows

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
        f"its view grid at a {n.bake_step:g} degree step (the roll axis is baked for models with rolled key "
        f"views), wall-clock time of the whole export, fastest of {n.bake_repeats}; baked error: the "
        "exporter's worst vertex error against the exact solver over the grid. " + player,
        "",
        "| sample | parts | key views | poses | triangles | grid cells | bake time | GLB size | corrective targets "
        "| baked error | player FPS, best / median | per-frame update |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ] + [f"| `{r['name']}` | {r['parts']} | {r['keys']} | {r['poses']} | {r['triangles']} | {cell(r['cells'], str)} | "
         f"{cell(r['bake_s'], lambda v: f'{v:.2f} s')} | {cell(r['glb_bytes'], lambda v: f'{v / 1024:.1f} KiB')} | "
         f"{cell(r['correctives'], str)} | {cell(r['error_pct'], lambda v: pct(v) + ' %')} | "
         + (f"{r['fps']:.0f} / {cell(r['fps_median'], lambda v: f'{v:.0f}')}" if isinstance(r["fps"], float)
            else str(r["fps"]))
         + f" | {cell(r['update_us'], lambda v: f'{v:.1f} us')} |" for r in rows]
    if n.skipped:
        lines += ["", "Skipped (not a valid model when the command ran): "
                  + "; ".join(f"`{name}`: {why}" for name, why in n.skipped) + "."]
    paper_names = {a.lower(): (c, d) for a, _, c, d, _ in PAPER_TABLE_1}
    same = [(r, paper_names[r["name"].lower()]) for r in rows if r["name"].lower() in paper_names]
    if same:
        lines += ["", "Models named as in the paper: " + "; ".join(
            f"`{r['name']}` has {r['parts']} parts and {r['keys']} key views (the paper's: {c} and {d})"
            for r, (c, d) in same) + "."]
    return "\n".join(lines) + "\n"


def section(samples: Sequence[Sample], skipped: Sequence[tuple[str, str]], settings: PaperSettings,
            work_dir: str | Path, bench: bool = True) -> Section:
    """Section 5 of the report (no figure)."""
    n = numbers(samples, skipped, settings, work_dir, bench)
    return Section(TITLE, prose(n), n)
