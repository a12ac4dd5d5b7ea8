"""Benchmark: crowds of toon25d characters in Godot 4.6 (its web build in headless Chromium).

Run:  .venv/bin/python benchmarks/bench_godot.py [--counts 1 10 100 300] [--json] [--write-docs]

Needs what `bash tools/setup.sh --test` installs: Godot 4.6's web build (tools/godot-web),
Chromium and the browser driver (tools/web). 2.5 to 3.5 minutes on the project's machine.

What it measures: the parade (27 parts, 684 cells), exported with the defaults, imported with the
addon's GLTFDocument extension once per renderer, then N Toon25DCharacters of it (each its own
duplicate of the imported scene; the GPU renderer's mesh and textures shared through the one
Toon25DData) on a grid, use_camera and billboard on, update_mode MANUAL, before a Camera3D that
orbits the crowd and bobs (it moves every frame, so every character's view changes every frame).
`runtime/godot/tests/bench_crowd4.gd` times each frame's `advance(1/60)` calls in GDScript
(Time.get_ticks_usec) and divides by N: the CPU cost per character per frame, median and 90th
percentile over 120 frames.

The crowds are timed with the render loop off (RenderingServer.render_loop_enabled: the same
scene, camera and calls, each frame ended at SceneTree.process_frame, the drawing skipped),
because SwiftShader draws one GPU-renderer parade in 40 to 90 ms, with the machine's load (the
vertex shader's table lookups, on the CPU: a 64x64 viewport draws it no faster): 100 or 300 of
them would take 4 to 27 s a frame. The small crowds (N up to
--drawn-max, 10) also run drawn: alternating bursts of static frames (the same characters drawn,
never advanced: the baseline) and updated frames, each frame ended at frame_post_draw; fps is the
median burst, the ratio the median of the back-to-back pairs' updated over static. On software WebGL drawing dominates (the GPU
renderer's ratio is 1 within the noise) and the browser's GPU process competes with the engine for
the two cores (drawn advance() times run higher than undrawn ones): the undrawn microseconds are
the figure.
Each renderer's crowds run in engine runs of their own, every one under the browser driver's
180 s limit on a page (puppeteer's protocol timeout).

A lone character's frame costs more per character than one in a crowd: the frame's first pass
over the characters runs cold, a cost per frame, not per character. The node's GPU update keeps
to one camera lookup and one read of each transform, StringName literals, the mode written only
when it changes, and the GPU mesh turned to the camera rather than the imported scene (turning
that marks its hidden part nodes moved too).

``--write-docs`` writes the figures into the docs' block ``bench:godot`` (README.md,
docs/godot.md), through benchmarks/figure_blocks.py.
"""
import argparse
import json
import os
import statistics
import sys
import tempfile
import time

from figure_blocks import conditions, figure, publish, table

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
# The harness is a test helper in tests/ (not a package): on the path, as the other benchmarks do.
sys.path.insert(0, os.path.join(REPO, "tests"))

SCRIPT = os.path.join(REPO, "runtime", "godot", "tests", "bench_crowd4.gd")
MODEL = os.path.join(REPO, "samples", "parade.toon.json")
GOAL_US = 50.0  # the GPU renderer's CPU budget per character per frame
RENDERERS = {"GPU": 0, "NODES": 1}


def export(model, folder):
    """The model exported with the defaults to folder/character.glb; its path."""
    from toon25d import InputError, read_source
    from toon25d.exporter import WriteError, export_model

    out = os.path.join(folder, "character.glb")
    try:
        export_model(read_source(model), out)
    except (InputError, WriteError) as e:
        sys.exit(f"bench_godot: toon25d export failed: {e}")
    return out


def plan(counts, nodes_counts, drawn_max, frames, drawn_frames, bursts):
    """The jobs for bench_crowd4.gd, one per engine run.

    Per renderer and N an undrawn case (the CPU figures: `frames` updated frames, twice), and for
    N up to drawn_max a drawn one (the frame rates: `bursts` pairs of static and updated bursts of
    drawn_frames / N frames, at least 8). Per renderer one run holds the undrawn crowds up to 100,
    one the drawn crowds, one each larger crowd: short runs keep the engine's memory and a failed
    run's cost small.
    """
    runs = []
    for renderer, ns in (("GPU", counts), ("NODES", nodes_counts)):
        small, drawn, large = [], [], []
        for n in ns:
            if n <= drawn_max:
                drawn.append({"renderer": RENDERERS[renderer], "count": n, "drawn": True,
                              "frames": max(8, drawn_frames // n), "bursts": bursts, "warmup": 3})
            cases = [{"renderer": RENDERERS[renderer], "count": n, "drawn": False,
                      "frames": frames, "bursts": 2, "warmup": 10}]
            if n <= 100:
                small += cases
            else:
                large.append(cases)
        runs += [cases for cases in [small, drawn] + large if cases]
    jobs = [{"glb": "res://character.glb", "cases": cases} for cases in runs]
    return jobs


def _name(r):
    name = r["renderer"] if r["active"] == r["renderer"] else f"{r['renderer']}->{r['active']}"
    return name


def fps_ratio(r):
    """Updated over static frame rate: the median of the back-to-back burst pairs' (a shared
    machine's load hits both of a pair alike)."""
    return statistics.median(u / s for u, s in zip(r["fps_update"], r["fps_static"]))


def tables(results):
    """The printed tables: the CPU per character (undrawn cases), the frame rates (drawn cases)."""
    cases = list(results)
    lines = ["advance() per character per frame, render loop off, us (then: the transform notifications"
             " after it, us per character; the crowd's advance() calls, ms a frame):",
             f"  {'renderer':8s} {'N':>4s} {'median':>8s} {'p90':>8s} {'min':>7s} {'notify':>7s} {'crowd ms':>9s}"
             f" {'frames':>6s}"]
    for r in cases:
        if r["drawn"]:
            continue
        crowd = statistics.median(r["update_us_per_frame"]) / 1000
        notify = statistics.median(r["notify_us_per_frame"]) / r["count"]
        lines.append(f"  {_name(r):8s} {r['count']:4d} {r['us_per_char_median']:8.1f} {r['us_per_char_p90']:8.1f}"
                     f" {r['us_per_char_min']:7.1f} {notify:7.1f} {crowd:9.2f} {r['frames']:6d}")
    lines += ["drawn every frame (SwiftShader): advance() us per character, frames per second:",
              f"  {'renderer':8s} {'N':>4s} {'median':>8s} {'p90':>8s} {'fps':>7s} {'static':>7s} {'ratio':>6s}"]
    for r in cases:
        if not r["drawn"]:
            continue
        fu, fs = statistics.median(r["fps_update"]), statistics.median(r["fps_static"])
        lines.append(f"  {_name(r):8s} {r['count']:4d} {r['us_per_char_median']:8.1f} {r['us_per_char_p90']:8.1f}"
                     f" {fu:7.2f} {fs:7.2f} {fps_ratio(r):6.2f}")
    return "\n".join(lines)



def figures_block(result: dict) -> str:
    """The docs' block ``bench:godot`` of one run: advance() per character per frame (median, render
    loop off) per crowd size and renderer, the largest crowd's whole cost, the drawn frame-rate
    ratios, then the conditions."""
    undrawn = {(r["renderer"], r["count"]): r for r in result["cases"] if not r["drawn"]}
    counts = sorted({n for _, n in undrawn})
    largest = counts[-1] if counts else None

    def cell(renderer, n):
        r = undrawn.get((renderer, n))
        if r is None:
            return "-"
        text = figure(r["us_per_char_median"], "µs")
        if n == largest and n > 1:
            text += f" ({figure(statistics.median(r['update_us_per_frame']) / 1000, 'ms')} for the crowd)"
        return text

    rows = [(str(n), cell("GPU", n), cell("NODES", n)) for n in counts]
    ratios = {}
    for r in result["cases"]:
        if r["drawn"]:
            ratios.setdefault(r["renderer"], []).append(fps_ratio(r))
    drawn = "; ".join(f"{name} {min(v):.2f} to {max(v):.2f}" for name, v in ratios.items())
    w, h = result["size"]
    lines = [table(("characters", "GPU renderer", "NODES renderer"), rows, right=True)]
    if drawn:
        lines += ["", f"Drawn, the updated frame rate over that of the same characters standing still: {drawn}."]
    lines += ["", conditions(result.get("load_average"), f"{w}x{h}, WebGL on SwiftShader, headless Chromium")]
    return "\n".join(lines)


def main(argv=None):
    from godot4_web import engine_missing, project_files, run_project
    from preview_browser import Browser, Missing

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", default=MODEL, help="a source model (default: the parade)")
    ap.add_argument("--counts", type=int, nargs="+", default=[1, 10, 100, 300], help="crowd sizes (GPU)")
    ap.add_argument("--nodes-counts", type=int, nargs="*", default=[1, 10, 100, 300],
                    help="crowd sizes for the NODES renderer (default: as --counts)")
    ap.add_argument("--drawn-max", type=int, default=10,
                    help="the largest N also run drawn (default 10: SwiftShader draws a GPU parade in ~85 ms)")
    ap.add_argument("--frames", type=int, default=60, help="updated frames a burst, undrawn (default 60, 2 bursts)")
    ap.add_argument("--drawn-frames", type=int, default=30,
                    help="frames a drawn burst times N (default 30: 30 frames at N=1, 8 at least)")
    ap.add_argument("--bursts", type=int, default=3, help="static / updated burst pairs, drawn (default 3)")
    ap.add_argument("--size", type=int, nargs=2, default=[480, 320], help="viewport pixels (default 480 320)")
    ap.add_argument("--timeout", type=int, default=170,
                    help="seconds one engine run may take (default 170: the driver's limit is 180)")
    ap.add_argument("--json", action="store_true", help="print the raw figures")
    ap.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = ap.parse_args(argv)
    missing = engine_missing()
    if missing:
        sys.exit(f"bench_godot: {missing}")
    start = time.time()
    jobs = plan(args.counts, args.nodes_counts, args.drawn_max, args.frames, args.drawn_frames, args.bursts)
    results, engine_errors, run_s = [], 0, []
    with tempfile.TemporaryDirectory() as folder:
        glb = export(args.model, folder)
        with open(glb, "rb") as f:
            glb_bytes = f.read()
        with open(SCRIPT, encoding="utf-8") as f:
            script = f.read()
        try:
            browser = Browser()
        except Missing as e:
            sys.exit(f"bench_godot: {e}")
        try:
            for spec in jobs:
                extra = {"character.glb": glb_bytes, "job.json": json.dumps(spec).encode()}
                files = project_files("bench_crowd4.gd", script, extra, size=tuple(args.size))
                t0 = time.time()
                run = run_project(files, timeout=args.timeout, size=tuple(args.size), browser=browser)
                run_s.append(round(time.time() - t0, 1))
                # The engine's own ERROR lines are counted, not fatal: the glTF import prints some.
                fatal = [e for e in run.errors if e.startswith(("SCRIPT ERROR", "USER ERROR", "Parse Error"))]
                if not run.done or fatal:
                    sys.exit(f"bench_godot: the engine did not finish {json.dumps(spec)}:\n{run.log()}")
                results += run.results
                engine_errors += sum(e.startswith("ERROR") for e in run.errors)
        finally:
            browser.close()
    result = {"model": os.path.relpath(args.model, REPO), "size": args.size, "jobs": jobs,
              "load_average": os.getloadavg()[0], "wall_s": time.time() - start,
              "run_s": run_s, "engine_errors": engine_errors, "cases": results}
    if args.write_docs:
        print(f"bench:godot written to {', '.join(publish('godot', figures_block(result))) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"Godot 4.6 web build, headless Chromium (SwiftShader), {args.size[0]}x{args.size[1]},"
          f" {os.path.basename(args.model)}; load average {result['load_average']:.1f}, {result['wall_s']:.0f} s"
          f" (engine runs: {', '.join(f'{t:.0f}' for t in run_s)} s)")
    print(tables(results))
    print(f"Goal: GPU at most {GOAL_US:.0f} us per character per frame."
          f" Engine ERROR lines: {result['engine_errors']}")


if __name__ == "__main__":
    main()
