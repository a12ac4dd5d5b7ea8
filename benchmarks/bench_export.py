"""Benchmark: the exporter on the largest model (the exporter's time and size bars).

Run:  .venv/bin/python benchmarks/bench_export.py [MODEL.toon.json] [--repeat 3] [--no-full] [--json]
      [--write-docs]

Without a model it takes the sample with the most triangles in samples/ (or, when
there is none, the synthetic 27-part / 8-view model of tests/export_models.big_doc).
It measures, best of --repeat runs each:

* the default-grid bake (yaw x pitch, 684 cells): `toon25d.exporter.bake`, and the
  whole export to bytes (bake + glTF layout); goal under 1 s;
* the full three-axis grid (24,624 cells, ``--roll on``); goal under 30 s;
* the default-grid GLB's size; goal under 2 MB (2,000,000 bytes);
* the ratio of the vectorized bake's solve against solving the cells one at a time
  (``ModelSolver.evaluate`` per cell, timed on every 10th cell and scaled up);
* where the time goes (precompute, solve, basis, fidelity, write) and the fidelity.

``--write-docs`` writes the figures into the docs' block ``bench:export`` (README.md), through
benchmarks/figure_blocks.py.
"""
import argparse
import glob
import json
import os
import sys
import time

import numpy as np

from figure_blocks import conditions, figure, publish, table

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

from toon25d.core import model_precompute, parse_model, read_model  # noqa: E402
from toon25d.exporter import BakeOptions, ExportOptions, GridOptions, bake, export_bytes, view_grid  # noqa: E402


def largest_sample():
    best, best_tris = None, -1
    for path in sorted(glob.glob(os.path.join(HERE, "..", "samples", "*.toon.json"))):
        model = read_model(path)
        tris = sum(len(p.triangles) for p in model.parts)
        if tris > best_tris:
            best, best_tris = model, tris
    return best


def figures_block(out: dict) -> str:
    """The docs' block ``bench:export`` of one run: a table of figure, measured, goal, then the
    conditions (a run with ``--no-full`` leaves the full-grid row out)."""
    d, o = out["default"], out["one_at_a_time"]
    stages = ", ".join(f"{k.replace('_', ' ')} {figure(v)}" for k, v in d["timings"].items() if k != "total")
    rows = [(f"export, default grid ({d['cells']:,} cells)",
             f"{figure(d['export_s'], 's')} to bytes (the bake {figure(d['bake_s'], 's')}: {stages})", "under 1 s")]
    full = out.get("full")
    if full:
        rows.append((f"export, full three-axis grid ({full['cells']:,} cells)",
                     f"{figure(full['export_s'], 's')} (the bake {figure(full['bake_s'], 's')})", "under 30 s"))
    rows += [("GLB size, default grid", f"{figure(d['size_bytes'] / 1e6, 'MB')}"
              + (f" (full grid {figure(full['size_bytes'] / 1e6, 'MB')})" if full else ""), "under 2 MB"),
             ("baked fidelity, every vertex at every cell",
              f"max {figure(100 * d['max_error'])}%, mean {figure(100 * d['mean_error'])}% of the height,"
              f" {d['correctives']} correctives" + (f" (full grid max {figure(100 * full['max_error'])}%)" if full else ""),
              "within 0.1%"),
             ("vectorized solve against one cell at a time",
              f"{o['ratio']:.1f}x faster ({figure(o['one_at_a_time_s'], 's')} against"
              f" {figure(o['vectorized_solve_s'], 's')} for the {o['cells']:,} cells)", "")]
    model = (f"{out['model']} ({out['parts']} parts, {out['key_views']} key views, {out['triangles']:,} triangles);"
             f" best of {out['repeat']}")
    return "\n".join([table(("figure", "measured", "goal"), rows), "", conditions(out.get("load_average"), model)])


def best_of(repeat, fn):
    times, result = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-full", action="store_true", help="skip the 24,624-cell grid")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = ap.parse_args()
    if args.model:
        model = read_model(args.model)
    else:
        model = largest_sample()
        if model is None:
            from export_models import big_doc
            model = parse_model(big_doc())
    out = {"model": model.name, "parts": len(model.parts),
           "key_views": sum(len(p.views) for p in model.poses), "poses": len(model.poses),
           "triangles": int(sum(len(p.triangles) for p in model.parts)),
           "vertices": int(sum(len(p.vertices) for p in model.parts)), "repeat": args.repeat}

    t_bake, b = best_of(args.repeat, lambda: bake(model))
    t_export, (data, _) = best_of(args.repeat, lambda: export_bytes(model))
    out["default"] = {"cells": b.grid.count, "bake_s": t_bake, "export_s": t_export, "size_bytes": len(data),
                      "timings": b.timings, "max_error": b.fidelity["maxError"], "mean_error": b.fidelity["meanError"],
                      "correctives": sum(p.correctives for p in b.parts)}

    # One cell at a time: every 10th cell of the default grid, scaled to all of them.
    solver = model_precompute(model)
    R = view_grid(model).rotations()
    subset = R[::10]
    t_one, _ = best_of(1, lambda: [solver.evaluate(r) for r in subset])
    t_vec, _ = best_of(args.repeat, lambda: solver.evaluate(R))
    per_cell = t_one / len(subset) * len(R)
    out["one_at_a_time"] = {"cells": len(R), "one_at_a_time_s": per_cell, "vectorized_solve_s": t_vec,
                            "ratio": per_cell / t_vec}

    if not args.no_full:
        full_options = BakeOptions(grid=GridOptions(roll="on"))
        cpu = time.process_time()
        t_full, bf = best_of(1, lambda: bake(model, full_options))
        cpu = time.process_time() - cpu
        out["full"] = {"cells": bf.grid.count, "bake_s": t_full, "bake_cpu_s": cpu, "timings": bf.timings,
                       "max_error": bf.fidelity["maxError"], "correctives": sum(p.correctives for p in bf.parts)}
        t_full_export, (full_data, _) = best_of(1, lambda: export_bytes(model, ExportOptions(bake=full_options)))
        out["full"].update(export_s=t_full_export, size_bytes=len(full_data))

    out["load_average"] = os.getloadavg()[0]
    if args.write_docs:
        print(f"bench:export written to {', '.join(publish('export', figures_block(out))) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    d = out["default"]

    def ok(good):
        return "ok" if good else "MISSED"

    print(f"{out['model']}: {out['parts']} parts, {out['key_views']} key views, {out['poses']} poses, "
          f"{out['triangles']} triangles, {out['vertices']} vertices")
    print(f"  default grid ({d['cells']} cells): bake {d['bake_s']:.3f} s, export to bytes {d['export_s']:.3f} s "
          f"(goal < 1 s: {ok(d['bake_s'] < 1.0)})")
    print("    " + ", ".join(f"{k} {v:.3f} s" for k, v in d["timings"].items()))
    print(f"  GLB size {d['size_bytes'] / 1e6:.3f} MB (goal < 2 MB: {ok(d['size_bytes'] < 2e6)})")
    print(f"  fidelity max {100 * d['max_error']:.4f}% mean {100 * d['mean_error']:.4f}% of height, "
          f"{d['correctives']} correctives")
    o = out["one_at_a_time"]
    print(f"  one cell at a time: {o['one_at_a_time_s']:.2f} s for {o['cells']} cells vs vectorized solve "
          f"{o['vectorized_solve_s']:.3f} s: {o['ratio']:.1f}x")
    if "full" in out:
        f = out["full"]
        print(f"  full grid ({f['cells']} cells): bake {f['bake_s']:.2f} s, {f['bake_cpu_s']:.1f} s of CPU "
              f"(goal < 30 s: {ok(f['bake_s'] < 30)}), "
              f"export {f['export_s']:.2f} s, {f['size_bytes'] / 1e6:.2f} MB, {f['correctives']} correctives, "
              f"max error {100 * f['max_error']:.4f}%")
        print("    " + ", ".join(f"{k} {v:.3f} s" for k, v in f["timings"].items()))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
