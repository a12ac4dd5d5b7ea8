"""Benchmark: the exact solver on the baked grids of the largest model.

Run:  .venv/bin/python benchmarks/bench_solve.py [MODEL.toon.json] [--json] [--write-docs]

Without a model it takes the sample with the most triangles in samples/ (or, if
there is none, a synthetic 27-part, 8-key-view model of ~7,000 triangles). It
times `model_precompute`, then `ModelSolver.evaluate` on the default grid
(yaw x pitch at 10 degrees: 36 x 19 = 684 views) and on the full three-axis
grid (36 x 19 x 36 = 24,624 views), and one view at a time for the ratio.

The full grid is solved streamed, chunk by chunk, as the bake consumes it (held whole it would be
some 1.5 GB of shapes for the largest model). ``--write-docs`` writes the figures into the docs'
block ``bench:solve`` (README.md), through benchmarks/figure_blocks.py.
"""
import argparse
import glob
import json
import os
import sys
import time

import numpy as np
from figure_blocks import conditions, figure, publish, table

from toon25d.core import euler_to_matrix, model_precompute, parse_model, read_model

HERE = os.path.dirname(os.path.abspath(__file__))


def figures_block(result: dict) -> str:
    """The docs' block ``bench:solve`` of one run: a table of figure, measured, goal, then the conditions."""

    def per_view(s, n):
        return figure(s / n * 1e6, "us")

    rows = [("solver precompute (what does not depend on the view)", figure(result["precompute_s"] * 1e3, "ms"), ""),
            (f"solver, {result['default_grid_views']:,} default-grid views",
             f"{figure(result['default_grid_s'], 's')} ({per_view(result['default_grid_s'], result['default_grid_views'])}"
             " a view)", "(part of the bake)"),
            (f"solver, {result['full_grid_views']:,} full-grid views, streamed",
             f"{figure(result['full_grid_s'], 's')} ({per_view(result['full_grid_s'], result['full_grid_views'])} a view)",
             "(part of the bake)"),
            ("one view at a time", f"{figure(result['one_view_at_a_time_s_per_view'] * 1e3, 'ms')} a view: the"
             f" vectorized solve is {result['vectorized_speedup']:.0f}x faster", "")]
    model = f"{result['model']} ({result['parts']} parts, {result['key_views']} key views, {result['triangles']:,} triangles)"
    return "\n".join([table(("figure", "measured", "goal"), rows), "",
                      conditions(result.get("load_average"), model)])


def grid_rotations(step=10.0, roll=False):
    yaw = np.arange(-180.0, 180.0, step)
    pitch = np.arange(-90.0, 90.0 + 1e-9, step)
    rolls = np.arange(-180.0, 180.0, step) if roll else np.array([0.0])
    Y, P, Rl = np.meshgrid(yaw, pitch, rolls, indexing="ij")
    return euler_to_matrix(Y.ravel(), P.ravel(), Rl.ravel())


def synthetic_model(parts=27, views=8, rings=6, segments=24, seed=0):
    rng = np.random.default_rng(seed)
    verts = [np.zeros(2)]
    for r in range(1, rings + 1):
        a = 2 * np.pi * (np.arange(segments) + 0.5 * (r % 2)) / segments
        verts.extend(np.column_stack([np.cos(a), np.sin(a)]) * r / rings)
    verts = np.array(verts)

    def ring(r, k):
        return 1 + (r - 1) * segments + (k % segments)

    tris = [[0, ring(1, k), ring(1, k + 1)] for k in range(segments)]
    for r in range(1, rings):
        for k in range(segments):
            if r % 2:
                tris += [[ring(r, k), ring(r + 1, k), ring(r + 1, k + 1)], [ring(r, k), ring(r + 1, k + 1), ring(r, k + 1)]]
            else:
                tris += [[ring(r, k), ring(r + 1, k - 1), ring(r + 1, k)], [ring(r, k), ring(r + 1, k), ring(r, k + 1)]]
    tris = np.array(tris)
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    flip = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    angles = [(0, 0, 0), (90, 0, 0), (-90, 0, 0), (180, 0, 0), (0, 90, 0), (0, -90, 0), (45, 20, 0), (-45, 20, 0)][:views]
    part_docs, entries = [], [dict() for _ in angles]
    for i in range(parts):
        center = rng.normal(0, 60, 2)
        v = verts * rng.uniform(15, 40) + center
        part_docs.append({"name": f"p{i}", "color": "#cc8844ff", "mesh": {"vertices": v.tolist(), "triangles": tris.tolist()}})
        for j in range(len(angles)):
            entries[j][f"p{i}"] = {} if j == 0 else {"transform": {
                "translate": rng.normal(0, 5, 2).tolist(), "rotate": float(rng.uniform(-20, 20)),
                "scale": rng.uniform(0.8, 1.2, 2).tolist()}}
    doc = {"format": "toon25d/model", "version": 1, "name": "synthetic", "parts": part_docs,
           "views": [{"name": f"v{j}", "rotation": {"yaw": y, "pitch": p, "roll": r}, "parts": entries[j]}
                     for j, (y, p, r) in enumerate(angles)]}
    return parse_model(doc)


def largest_sample():
    best, best_tris = None, -1
    for path in glob.glob(os.path.join(HERE, "..", "samples", "*.toon.json")):
        model = read_model(path)
        tris = sum(len(p.triangles) for p in model.parts)
        if tris > best_tris:
            best, best_tris = model, tris
    return best


def timed(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = ap.parse_args()
    model = read_model(args.model) if args.model else (largest_sample() or synthetic_model())
    tris = sum(len(p.triangles) for p in model.parts)
    keys = sum(len(p.views) for p in model.poses)
    t_pre, solver = timed(lambda: model_precompute(model))
    default, full = grid_rotations(), grid_rotations(roll=True)
    t_default, _ = timed(lambda: solver.evaluate(default))
    # The full grid streams chunk by chunk, as the bake consumes it: held whole
    # it would be ~1.5 GB of shapes for the largest model.
    t_full, _ = timed(lambda: sum(len(s.rotations) for _, s in solver.iter_evaluate(full)), repeat=1)
    sample = default[:: max(1, len(default) // 50)]
    t_loop, _ = timed(lambda: [solver.evaluate(R) for R in sample], repeat=1)
    per_view_loop = t_loop / len(sample)
    result = {
        "model": model.name, "parts": len(model.parts), "key_views": keys, "triangles": tris,
        "precompute_s": t_pre, "default_grid_views": len(default), "default_grid_s": t_default,
        "full_grid_views": len(full), "full_grid_s": t_full,
        "one_view_at_a_time_s_per_view": per_view_loop,
        "vectorized_speedup": per_view_loop / (t_default / len(default)),
        "load_average": os.getloadavg()[0],
    }
    if args.write_docs:
        print(f"bench:solve written to {', '.join(publish('solve', figures_block(result))) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"{model.name}: {len(model.parts)} parts, {keys} key views, {tris} triangles")
        print(f"  precompute            {t_pre * 1e3:8.1f} ms")
        print(f"  default grid  {len(default):6d} views {t_default:8.3f} s   ({t_default / len(default) * 1e6:.0f} us/view)")
        print(f"  full grid     {len(full):6d} views {t_full:8.3f} s   ({t_full / len(full) * 1e6:.0f} us/view)")
        print(f"  one view at a time          {per_view_loop * 1e3:8.2f} ms/view  "
              f"(vectorized is {result['vectorized_speedup']:.0f}x faster)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
