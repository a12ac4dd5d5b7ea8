"""Smooth mode between grid cells against the exact solver, every sample.

The player's smooth mode blends the cells around a view (multilinear, rotations on the
circle); between cells that differs from the exact solver wherever a part changes faster
than the grid can follow. This measures it: per sample, 300 seeded random views at roll 0,
more than 10 degrees from the poles, and the largest vertex distance of the visible parts
(percent of the model's base-view height): max and 95th percentile. The quality bar asks
for 1% max and 0.3% at the 95th percentile at the default 10-degree grid.

    .venv/bin/python benchmarks/bench_between_cells.py [--views N] [--step DEG] [--json] [--write-docs]

``--write-docs`` measures both the default export (extra grid nodes where smooth mode needs
them, exporter/grid_refine.py) and the coarse grid (``--refine off``), and writes the table into
the docs' block ``bench:between-cells`` (README.md, docs/file-format.md), through
benchmarks/figure_blocks.py.

The error left is each part's bend between the cells: blending the coarse cells with
Catmull-Rom weights, or the exact eq. 3 weights and turn at run time with only the shape
residual blended, leaves most of the cat's tail error; only more nodes (or a skeleton) follow it.

    .venv/bin/python benchmarks/bench_between_cells.py --refine off    # the coarse grid alone
"""
import argparse
import json
import os
import sys
import tempfile
import time

import numpy as np
from figure_blocks import conditions, figure, publish, table

from toon25d.core import read_model
from toon25d.exporter import ExportOptions, export_model
from toon25d.exporter.bake import BakeOptions
from toon25d.exporter.grid_refine import RefineOptions
from toon25d.exporter.view_grid import GridOptions
from toon25d.reports.smooth_mode import player_errors
from toon25d.runtime import load_character

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples")


def measure(names: list[str], views: np.ndarray, step: float, refine: bool, quiet: bool) -> dict:
    """Per sample: the error of smooth mode against the solver at `views` (percent of the height,
    max and 95th percentile, the worst view), the file's cells and size, and the export's time."""
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            src = os.path.join(SAMPLES, f"{name}.toon.json")
            out = os.path.join(tmp, f"{name}.glb")
            t = time.perf_counter()
            export_model(src, out, ExportOptions(bake=BakeOptions(grid=GridOptions(step=step),
                                                                  refine=RefineOptions(enabled=refine))))
            seconds = time.perf_counter() - t
            e = player_errors(load_character(out), read_model(src), views)
            ch = load_character(out)
            rows[name] = {"max": 100 * float(e.max()), "p95": 100 * float(np.percentile(e, 95)),
                          "cells": ch.cell_count, "mb": os.path.getsize(out) / 1e6, "export_s": seconds,
                          "worst_view": [float(x) for x in views[int(np.argmax(e))]]}
            if not quiet:
                r = rows[name]
                print(f"{name:8s} max {r['max']:6.2f}%  p95 {r['p95']:5.2f}%  {r['cells']:6d} cells  {r['mb']:5.2f} MB"
                      f"   worst at {[round(a, 1) for a in r['worst_view'][:2]]}", flush=True)
    return rows


def figures_block(refined: dict, coarse: dict, views: int, load_average: float | None) -> str:
    """The docs' block ``bench:between-cells``: per sample, smooth mode's error against the solver
    with the default export and on the coarse grid, the cells, the file sizes and the export time."""

    def pair(r):
        return f"{r['max']:.2f}% / {r['p95']:.2f}%"

    rows = []
    for name, r in refined.items():
        c = coarse[name]
        extra = r["cells"] != c["cells"]
        rows.append((name, pair(r), pair(c), f"{r['cells']:,}" + (f" ({r['cells'] / c['cells']:.1f}x)" if extra else ""),
                     figure(r["mb"]) + (f" ({figure(c['mb'])})" if extra else ""),
                     "-" if r.get("export_s") is None else figure(r["export_s"])))
    header = ("sample", "smooth mode, max / 95th percentile", "coarse grid (`--refine off`)",
              "cells (against the coarse grid)", "MB (coarse)", "export s")
    return "\n".join([table(header, rows), "",
                      conditions(load_average, f"{views} views; percent of the height; the bar 1% / 0.3%;"
                                               " export_model with the defaults, one run")])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--views", type=int, default=300)
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--refine", choices=("auto", "off"), default="auto")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write-docs", action="store_true",
                    help="measure the default and the coarse grid and write the table into the docs' block")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(2)
    views = np.column_stack([rng.uniform(-180, 180, args.views), rng.uniform(-80, 80, args.views),
                             np.zeros(args.views)])
    names = sorted(f[:-len(".toon.json")] for f in os.listdir(SAMPLES) if f.endswith(".toon.json"))
    rows = measure(names, views, args.step, args.refine == "auto", args.json)
    if args.write_docs:
        other = measure(names, views, args.step, args.refine != "auto", args.json)
        refined, coarse = (rows, other) if args.refine == "auto" else (other, rows)
        block = figures_block(refined, coarse, args.views, os.getloadavg()[0])
        print(f"bench:between-cells written to {', '.join(publish('between-cells', block)) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        json.dump({"step": args.step, "views": args.views, "samples": rows}, sys.stdout, indent=1)
        print()


if __name__ == "__main__":
    main()
