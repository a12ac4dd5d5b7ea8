"""Benchmark: crowds of toon25d characters in Godot 4.6 (its web build in headless Chromium).

Run:  .venv/bin/python benchmarks/bench_godot.py [--counts 1 10 100 300] [--json]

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
the figure. GPU* rows run the proposed update (bench_crowd4.gd ProposedCharacter, a subclass of
the node overriding _update_gpu); the profile times the pieces of the node's GPU update in a copy.
Each renderer's crowds run in engine runs of their own, every one under the browser driver's
180 s limit on a page (puppeteer's protocol timeout).

Measured on the project's machine (2 cores, no GPU, WebGL on SwiftShader, Chromium headless),
480x320, two runs at load averages 3.7 and 3.6 (others' jobs on the same cores), us per character
per frame, median (p90), run 1 / run 2:

    advance(), undrawn    GPU                  GPU* (proposed)      NODES
      N = 1               90 (130) / 75 (100)  85 (110) / 70 (96)   1250 (1748) / 1533 (2281)
      N = 10              27 (39) / 27 (39)    21 (30) / 21 (52)    784 (1096) / 912 (1243)
      N = 100             17 (20) / 21 (28)    11 (16) / 16 (21)    713 (816) / 777 (899)
      N = 300             16 (21) / 17 (23)    11 (14) / 14 (16)    810 (978) / 826 (1137)
    the transform notifications after advance() (N = 100, 300): GPU 4.7 to 6.6, GPU* 0.7 to 1.1,
      NODES 8.5 to 9.8; a 300-character crowd's advance() calls: GPU 4.9 / 5.0 ms a frame, GPU*
      3.2 / 4.1 ms, NODES 243 / 248 ms
    drawn, fps updated / static (ratio): GPU N=1 20.2 / 20.9 (0.96), 10.6 / 11.0 (0.95); N=10
      2.61 / 2.65 (0.99), 1.37 / 1.36 (1.02); NODES N=1 26.2 / 38.3 (0.68), 20.4 / 28.7 (0.73);
      N=10 4.44 / 10.47 (0.39), 4.39 / 8.40 (0.53)

The GPU renderer is within the 50 us goal from N=10 up, 40 to 50 times cheaper than NODES. A lone
character costs 70 to 90 us: the frame's first pass over the characters costs about 70 us more
than a second pass in the same frame (the profile, N=1: advance() 93 us, called again 24 us), a
cost per frame, not per character (caches gone cold in the idle between frames, most likely). Where a warm update goes (the profile, N=100, us per character net of the clock): the
billboard 3.6 (turning the character's root also marks its 27 hidden part nodes' transforms
changed, which costs the scene tree 5 more after the scripts: the notify figure), the four
set_shader_parameter calls 2.4, the angles 2.0, the two get_camera calls, the time wrap,
has_connections with String names and the pose time 0.5 to 1.1 each. The proposed update (turn the
GPU mesh instead of the root; one get_camera and one read of each transform; StringName literals;
smooth_mode written only when the mode changes) drew the same pixels (1 and 4 characters, 7 orbit
frames, 320x240) and costs 18 to 35% less in advance(), about 80% less in notifications (GPU*).
"""
import argparse
import contextlib
import io
import json
import os
import statistics
import sys
import tempfile
import time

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
    from toon25d.main import main as toon25d_main

    out = os.path.join(folder, "character.glb")
    with contextlib.redirect_stdout(io.StringIO()) as said:  # its summary line, kept out of --json
        code = toon25d_main(["export", model, "-o", out])
    if code:
        sys.exit(f"bench_godot: toon25d export failed: {said.getvalue()}")
    return out


def plan(counts, nodes_counts, drawn_max, frames, drawn_frames, bursts, profiles, proposed=True):
    """The jobs for bench_crowd4.gd, one per engine run.

    Per renderer and N an undrawn case (the CPU figures: `frames` updated frames, twice), for the
    GPU renderer one more with the proposed update (bench_crowd4.gd's ProposedCharacter), and for
    N up to drawn_max a drawn one (the frame rates: `bursts` pairs of static and updated bursts of
    drawn_frames / N frames, at least 8). Per renderer one run holds the undrawn crowds up to 100
    (and, the first, the profiles), one the drawn crowds, one each larger crowd: the browser
    driver gives up on a page after 180 s (puppeteer's protocol timeout), so each run stays well
    under it.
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
            if renderer == "GPU" and proposed:
                cases.append(dict(cases[-1], proposed=True))
            if n <= 100:
                small += cases
            else:
                large.append(cases)
        runs += [cases for cases in [small, drawn] + large if cases]
    jobs = [{"glb": "res://character.glb", "cases": cases} for cases in runs]
    if profiles:
        if not jobs:
            jobs.append({"glb": "res://character.glb", "cases": []})
        jobs[0]["profiles"] = [{"count": n, "frames": 60} for n in profiles]
    return jobs


def _name(r):
    name = r["renderer"] if r["active"] == r["renderer"] else f"{r['renderer']}->{r['active']}"
    return name + "*" if r.get("proposed") else name


def fps_ratio(r):
    """Updated over static frame rate: the median of the back-to-back burst pairs' (a shared
    machine's load hits both of a pair alike)."""
    return statistics.median(u / s for u, s in zip(r["fps_update"], r["fps_static"]))


def tables(results):
    """The printed tables: the CPU per character (undrawn cases), the frame rates (drawn cases)."""
    cases = [r for r in results if not r.get("profile")]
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


def profile_lines(results):
    """The GPU renderer's update by piece (the profiles)."""
    lines = []
    for r in results:
        if not r.get("profile"):
            continue
        lines.append(f"GPU advance() by piece, N={r['count']}, {r['frames']} undrawn frames, us per character"
                     f" (each piece includes one clock reading, {r['clock_us']:.2f} us):")
        for k in ("pose_time", "get_camera", "angles", "time_wrap", "set_shader_parameter", "has_connections",
                  "billboard"):
            lines.append(f"  {k:22s} {r[k]:7.2f}")
        lines.append(f"  {'(timed copy, whole)':22s} {r['copy']:7.2f}")
        lines.append(f"  advance() {r['advance']:.2f}, called again in the same frame {r['advance_again']:.2f}")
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
    ap.add_argument("--profile", type=int, nargs="*", default=[1, 100],
                    help="profile the GPU update at these N (default 1 100)")
    ap.add_argument("--no-proposed", action="store_true", help="leave out the GPU* (proposed update) cases")
    ap.add_argument("--size", type=int, nargs=2, default=[480, 320], help="viewport pixels (default 480 320)")
    ap.add_argument("--timeout", type=int, default=170,
                    help="seconds one engine run may take (default 170: the driver's limit is 180)")
    ap.add_argument("--json", action="store_true", help="print the raw figures")
    args = ap.parse_args(argv)
    missing = engine_missing()
    if missing:
        sys.exit(f"bench_godot: {missing}")
    start = time.time()
    jobs = plan(args.counts, args.nodes_counts, args.drawn_max, args.frames, args.drawn_frames, args.bursts,
                args.profile, not args.no_proposed)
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
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"Godot 4.6 web build, headless Chromium (SwiftShader), {args.size[0]}x{args.size[1]},"
          f" {os.path.basename(args.model)}; load average {result['load_average']:.1f}, {result['wall_s']:.0f} s"
          f" (engine runs: {', '.join(f'{t:.0f}' for t in run_s)} s)")
    print(tables(results))
    print(f"GPU*: the proposed update (bench_crowd4.gd ProposedCharacter). Goal: GPU at most {GOAL_US:.0f} us"
          f" per character per frame. Engine ERROR lines: {result['engine_errors']} (the glTF import's)")
    prof = profile_lines(results)
    if prof:
        print(prof)


if __name__ == "__main__":
    main()
