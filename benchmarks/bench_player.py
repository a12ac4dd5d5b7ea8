"""Benchmark: the player (toon25d.runtime) on the largest sample, against its quality bars.

Run:  .venv/bin/python benchmarks/bench_player.py [MODEL.toon.json] [--samples N] [--json]

Without a model it takes the sample with the most triangles in samples/. It
exports the model to a temporary `.glb`, then runs what `toon25d bench` runs
(offscreen 512x512 through EGL): the player's FPS over a turntable in smooth
mode, the static rate of the same triangles (its limit), the per-frame update
in microseconds, and solving the view per frame with the core solver instead.
Goals: >= 300 FPS, >= 80% of the static rate, update < 50 us, >= 100x cheaper
than solving. The figures depend on the machine's load (it prints the load
average): on a shared 2-core machine run it twice.
"""
import argparse
import glob
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def largest_sample():
    from toon25d.core import read_model

    best, size = None, -1
    for path in sorted(glob.glob(os.path.join(HERE, "..", "samples", "*.toon.json"))):
        n = sum(len(p.triangles) for p in read_model(path).parts)
        if n > size:
            best, size = path, n
    return best


def main(argv=None):
    from toon25d.cli.cmd_bench import bench_file, report_lines
    from toon25d.cli.inputs import load_file

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", help="a source model (default: the largest sample)")
    ap.add_argument("--samples", type=int, default=0, help="multisampling (default 0)")
    ap.add_argument("--json", action="store_true")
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
    met = [v for v in result["met"].values() if v is not None]
    return 0 if all(met) else 2


if __name__ == "__main__":
    sys.exit(main())
