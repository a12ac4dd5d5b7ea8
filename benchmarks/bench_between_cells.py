"""Smooth mode between grid cells against the exact solver, every sample.

The player's smooth mode blends the cells around a view (multilinear, rotations on the
circle); between cells that differs from the exact solver wherever a part changes faster
than the grid can follow. This measures it: per sample, 300 seeded random views at roll 0,
more than 10 degrees from the poles, and the largest vertex distance of the visible parts
(percent of the model's base-view height): max and 95th percentile. The quality bar asks
for 1% max and 0.3% at the 95th percentile at the default 10-degree grid.

    .venv/bin/python benchmarks/bench_between_cells.py [--views N] [--step DEG] [--json]

Figures (the project's 2-core machine; 300 views, seed 2; percent of the height, max / p95).
"Before" is the blend of the exact cells with no rigid turn (what the first exporter's files
showed, up to their 0.1% at cells); "turns" has each part's rigid turn in its node rotation on
the coarse 10-degree grid (`--refine off`); "refined" is the default export, with extra grid
nodes where smooth mode needs them (exporter/grid_refine.py), and its file size:

    sample   before         turns          refined        bar 1% / 0.3%   cells (coarse 684)   MB (coarse)   export s
    cat      18.13 / 4.82   10.57 / 3.37   0.38 / 0.27    met             3,300 (4.8x)        4.06 (0.97)   2.78
    mouse    12.85 / 3.29    4.19 / 1.29   0.30 / 0.24    met             2,059 (3.0x)        1.90 (0.72)   1.45
    turtle    4.32 / 1.81    4.32 / 1.80   0.65 / 0.25    met             5,076 (7.4x)        6.95 (1.12)   3.23
    chick     1.52 / 0.54    1.31 / 0.33   0.33 / 0.25    met               779 (1.1x)        0.38 (0.34)   0.36
    parade    0.68 / 0.32    0.69 / 0.27   0.69 / 0.27    met (no extra)    684               1.96          0.96
    robot        -           0.37 / 0.19   0.37 / 0.19    met (no extra)    684               0.88
    ghost     0.12 / 0.10    0.12 / 0.10   0.12 / 0.10    met (no extra)  24,624 (roll axis)  5.65

(Export times: `export_model` with the default options, best of 2-3, quiet machine.) Splitting
every interval the estimates asked for in one go, instead of the worse half per round, met the
bar too but with 35% more cells (cat 4,480, turtle 6,380).

Also tried on the cat (exact node values, no file): Catmull-Rom blending of the 10-degree cells
7.3% max; the exact eq. 3 weights and turn at run time, with only the shape residual blended,
10.2%: the error is the tail's bend, which only more nodes (or a skeleton) follow.

    .venv/bin/python benchmarks/bench_between_cells.py --refine off    # the "turns" column
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

from toon25d.core import read_model
from toon25d.exporter import ExportOptions, export_model
from toon25d.exporter.bake import BakeOptions
from toon25d.exporter.grid_refine import RefineOptions
from toon25d.exporter.view_grid import GridOptions
from toon25d.reports.smooth_mode import player_errors
from toon25d.runtime import load_character

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--views", type=int, default=300)
    ap.add_argument("--step", type=float, default=10.0)
    ap.add_argument("--refine", choices=("auto", "off"), default="auto")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(2)
    views = np.column_stack([rng.uniform(-180, 180, args.views), rng.uniform(-80, 80, args.views),
                             np.zeros(args.views)])
    names = sorted(f[:-len(".toon.json")] for f in os.listdir(SAMPLES) if f.endswith(".toon.json"))
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            src = os.path.join(SAMPLES, f"{name}.toon.json")
            out = os.path.join(tmp, f"{name}.glb")
            export_model(src, out, ExportOptions(bake=BakeOptions(grid=GridOptions(step=args.step),
                                                                  refine=RefineOptions(enabled=args.refine == "auto"))))
            e = player_errors(load_character(out), read_model(src), views)
            ch = load_character(out)
            rows[name] = {"max": 100 * float(e.max()), "p95": 100 * float(np.percentile(e, 95)),
                          "cells": ch.cell_count, "mb": os.path.getsize(out) / 1e6,
                          "worst_view": [float(x) for x in views[int(np.argmax(e))]]}
            if not args.json:
                r = rows[name]
                print(f"{name:8s} max {r['max']:6.2f}%  p95 {r['p95']:5.2f}%  {r['cells']:6d} cells  {r['mb']:5.2f} MB"
                      f"   worst at {[round(a, 1) for a in r['worst_view'][:2]]}", flush=True)
    if args.json:
        json.dump({"step": args.step, "views": args.views, "samples": rows}, sys.stdout, indent=1)
        print()


if __name__ == "__main__":
    main()
