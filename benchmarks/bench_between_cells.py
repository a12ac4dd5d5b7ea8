"""Smooth mode between grid cells against the exact solver, every sample.

The player's smooth mode blends the cells around a view (multilinear, rotations on the
circle); between cells that differs from the exact solver wherever a part changes faster
than the grid can follow. This measures it: per sample, 300 seeded random views at roll 0,
more than 10 degrees from the poles, and the largest vertex distance of the visible parts
(percent of the model's base-view height): max and 95th percentile. The quality bar asks
for 1% max and 0.3% at the 95th percentile at the default 10-degree grid.

    .venv/bin/python benchmarks/bench_between_cells.py [--views N] [--step DEG] [--json]

Figures are in the header of `exporter/bake.py` and in the closing notes.
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.exporter import ExportOptions, export_model
from toon25d.exporter.bake import BakeOptions
from toon25d.exporter.view_grid import GridOptions
from toon25d.runtime import Player, load_character

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples")


def between_cell_errors(glb, model, views):
    """(len(views),) largest vertex distance of the visible parts / height, player vs solver."""
    ch = load_character(glb)
    player = Player(ch)
    sol = model_precompute(model).evaluate(np.stack([euler_to_matrix(*v) for v in views]))
    H = ch.height / ch.model_scale
    out = np.zeros(len(views))
    for n, v in enumerate(views):
        f = player.update(*v)
        for i in range(ch.part_count):
            if sol.colors[n, i, 3] <= ch.hidden_alpha or not f.visible[i]:
                continue
            mine = f.placed_in_view(i) / ch.model_scale
            out[n] = max(out[n], float(np.linalg.norm(mine - sol.shapes[i][n], axis=1).max()) / H)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--views", type=int, default=300)
    ap.add_argument("--step", type=float, default=10.0)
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
            export_model(src, out, ExportOptions(bake=BakeOptions(grid=GridOptions(step=args.step))))
            e = between_cell_errors(out, read_model(src), views)
            rows[name] = {"max": 100 * float(e.max()), "p95": 100 * float(np.percentile(e, 95)),
                          "worst_view": [float(x) for x in views[int(np.argmax(e))]]}
            if not args.json:
                r = rows[name]
                print(f"{name:8s} max {r['max']:6.2f}%  p95 {r['p95']:5.2f}%   worst at {r['worst_view'][:2]}", flush=True)
    if args.json:
        json.dump({"step": args.step, "views": args.views, "samples": rows}, sys.stdout, indent=1)
        print()


if __name__ == "__main__":
    main()
