"""Benchmark: the player (toon25d.runtime) on the largest sample, against its quality bars.

Run:  .venv/bin/python benchmarks/bench_player.py [MODEL.toon.json] [--samples N] [--json] [--write-docs]

Without a model it takes the sample with the most triangles in samples/. It
exports the model to a temporary `.glb`, then runs what `toon25d bench` runs
(offscreen 512x512 through EGL): the player's FPS over a turntable in smooth
mode, the static rate of the same triangles (its limit), the per-frame update
in microseconds, and solving the view per frame with the core solver instead.
Goals: >= 300 FPS, >= 80% of the static rate, update < 50 us, >= 100x cheaper
than solving. The figures depend on the machine's load (it prints the load
average): on a shared 2-core machine run it twice.

``--write-docs`` writes the figures into the docs' block ``bench:player`` (README.md,
docs/player.md), or ``bench:player-msaaN`` with ``--samples N`` (benchmarks/figure_blocks.py).
"""
import argparse
import glob
import json
import os
import sys

from figure_blocks import conditions, figure, publish, table

HERE = os.path.dirname(os.path.abspath(__file__))


def largest_sample():
    from toon25d.core import read_model

    best, size = None, -1
    for path in sorted(glob.glob(os.path.join(HERE, "..", "samples", "*.toon.json"))):
        n = sum(len(p.triangles) for p in read_model(path).parts)
        if n > size:
            best, size = path, n
    return best


def figures_block(result: dict) -> tuple[str, str]:
    """The docs' figure block of one run: its name (``player``, or ``player-msaaN`` with
    multisampling) and its markdown (a table of figure, measured, goal; the conditions)."""
    samples = result.get("samples") or 0

    def median(key):
        return f" (median {figure(result[key])})" if result.get(key) is not None else ""

    w, h = result["size"]
    rows = [(f"player at {w}x{h}, {f'{samples}x multisampling' if samples else 'no multisampling'}",
             f"{figure(result['fps'], 'FPS')}{median('fps_median')}", "at least 300")]
    if result.get("static_fps") is not None:
        rows.append(("static: the same triangles, nothing computed per frame",
                     f"{figure(result['static_fps'], 'FPS')}{median('static_fps_median')}", ""))
    rows += [("player against drawing the same triangles statically",
              f"{100 * result['static_fraction']:.0f}%", "at least 80%"),
             ("per-frame update (rotation to part values), smooth", figure(result["update_us"], "us")
              + (f" (limited {figure(result['update_limited_us'], 'us')})"
                 if result.get("update_limited_us") is not None else ""), "under 50 us")]
    if result.get("solve_us") is not None:
        rows.append(("solving the view per frame instead",
                     f"{figure(result['solve_us'], 'us')}: {result['solver_ratio']:.0f}x the update", "at least 100x"))
    load = result.get("load_average")
    body = "\n".join([
        table(("figure", "measured", "goal"), rows), "",
        conditions(load[0] if isinstance(load, list) else load,
                   f"{result['model']} ({result['parts']} parts, {result['triangles']:,} triangles),"
                   f" {result.get('renderer') or 'Mesa llvmpipe'}")])
    return ("player" if not samples else f"player-msaa{samples}"), body


def main(argv=None):
    from toon25d.player_benchmark import bench_file, report_lines
    from toon25d import open as load_file

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", help="a source model (default: the largest sample)")
    ap.add_argument("--samples", type=int, default=0, help="multisampling (default 0)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = ap.parse_args(argv)
    model = args.model or largest_sample()
    if model is None:
        print("bench_player: no samples/*.toon.json and no model given", file=sys.stderr)
        return 1
    result = bench_file(load_file(model), model, samples=args.samples)
    result["file"] = os.path.relpath(model)
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(f"{os.path.relpath(model)}:")
        print("\n".join(report_lines(result)))
    if args.write_docs:
        name, body = figures_block(result)
        print(f"bench:{name} written to {', '.join(publish(name, body)) or 'no file (unchanged)'}", file=sys.stderr)
    met = [v for v in result["met"].values() if v is not None]
    return 0 if all(met) else 2


if __name__ == "__main__":
    sys.exit(main())
