"""Benchmark: crowds of toon25d characters in Godot 4.6 (its web build in headless Chromium).

Run:  .venv/bin/python benchmarks/bench_godot.py [--counts 1 10 100 300] [--json]

Needs what `bash tools/setup.sh --test` installs: Godot 4.6's web build (tools/godot-web),
Chromium and the browser driver (tools/web). About 3 minutes on the project's machine.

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
because SwiftShader draws one GPU-renderer parade in about 85 ms (the vertex shader's table
lookups on the CPU): 100 or 300 of them would take 8 to 25 s a frame. The small crowds (N up to
--drawn-max, 10) also run drawn: alternating bursts of static frames (the same characters drawn,
never advanced: the baseline) and updated frames, each frame ended at frame_post_draw; fps is the
median burst and the ratio updated over static. On software WebGL drawing dominates (the GPU
renderer's ratio is 1 within the noise) and the browser's GPU process competes with the engine for
the two cores (drawn advance() times run higher than undrawn ones): the undrawn microseconds are
the figure. GPU* rows run the proposed update (bench_crowd4.gd ProposedCharacter, a subclass of
the node overriding _update_gpu); the profile times the pieces of the node's GPU update in a copy.
Each renderer's crowds run in engine runs of their own, every one under the browser driver's
180 s limit on a page (puppeteer's protocol timeout).

Measured on the project's machine (2 cores, no GPU, WebGL on SwiftShader, Chromium headless),
480x320, two runs at load averages 4.6 and 4.6 (others' jobs on the same cores):

    advance() per character per frame, undrawn, us: median (p90)
      N     GPU                    GPU* (proposed)      NODES
      1     140 (182) / 70 (130)   - / 40 (91)          1513 (2124) / 1098 (1537)
      10    37 (47) / 24 (54)      - / 18 (43)          1164 (1771) / 749 (919)
      100   26 (40) / 18 (22)      - / 12 (18)          1143 (1419) / 858 (1219)
      300   21 (27) / 15 (22)      - / 10 (12)          1036 (1343) / 831 (1186)
    drawn, fps updated / static (ratio): GPU N=1 8.9/9.5 (0.94), 10.9/10.3 (1.06); N=10 1.7/1.4,
      1.3/1.3 (1.02); NODES N=1 22.7/33.3 (0.68), 20.9/34.4 (0.61); N=10 4.9/11.1 (0.44),
      6.9/13.9 (0.49)

The GPU renderer is within the 50 us goal from N=10 up (a 300-character crowd: 4.5 to 6.4 ms of
GDScript a frame; NODES: 250 to 310 ms). A lone character's frame costs 70 to 140 us: the frame's
first pass over the characters runs cold (the profile: advance() 82 us at N=1, called again in
the same frame 22 us), a fixed cost per frame, not per character. Where a warm update goes (the
profile, N=100, us per character net of the clock): the billboard 4.2 (turning the character's
root marks its 27 hidden part nodes' transforms changed too), the four set_shader_parameter
calls 3.0, the angles 2.0, the rest (two get_camera calls, has_connections with String names,
the time wrap, the calls between advance, update_view, _update_gpu and _billboard) about 1 each.
The proposed update (turn the GPU mesh instead of the root; one get_camera and one read of each
transform; StringName literals; smooth_mode written only when the mode changes) draws the same
pixels and costs a third less (GPU* rows).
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
    """The jobs for bench_crowd4.gd, one per engine run: per renderer and N an undrawn case (the
    CPU figures), for the GPU renderer one more with the proposed update (bench_crowd4.gd's
    ProposedCharacter), and for N up to drawn_max a drawn one (the frame rates). A renderer's crowds up
    to 100 share a run, each larger crowd has its own, the profiles join the first: the browser
    driver gives up on a page after 180 s (puppeteer's protocol timeout), so every run stays
    well under it."""
    runs = []
    for renderer, ns in (("GPU", counts), ("NODES", nodes_counts)):
        small, large = [], []
        for n in ns:
            cases = []
            if n <= drawn_max:
                cases.append({"renderer": RENDERERS[renderer], "count": n, "drawn": True,
                              "frames": drawn_frames, "bursts": bursts, "warmup": 3})
            cases.append({"renderer": RENDERERS[renderer], "count": n, "drawn": False,
                          "frames": frames, "bursts": 2, "warmup": 10})
            if renderer == "GPU" and proposed:
                cases.append(dict(cases[-1], proposed=True))
            if n <= 100:
                small += cases
            else:
                large.append(cases)
        runs += ([small] if small else []) + large
    jobs = [{"glb": "res://character.glb", "cases": cases} for cases in runs]
    if profiles:
        if not jobs:
            jobs.append({"glb": "res://character.glb", "cases": []})
        jobs[0]["profiles"] = [{"count": n, "frames": 60} for n in profiles]
    return jobs


def _name(r):
    name = r["renderer"] if r["active"] == r["renderer"] else f"{r['renderer']}->{r['active']}"
    return name + "*" if r.get("proposed") else name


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
                     f" {fu:7.2f} {fs:7.2f} {fu / fs:6.2f}")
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
        lines.append(f"  advance() {r['advance']:.2f}, again in the same frame {r['advance_again']:.2f};"
                     f" the proposed update (a copy) {r['proposed']:.2f}")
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
    ap.add_argument("--drawn-frames", type=int, default=12, help="frames a burst, drawn (default 12)")
    ap.add_argument("--bursts", type=int, default=2, help="static / updated burst pairs, drawn (default 2)")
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
    results, engine_errors = [], 0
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
                run = run_project(files, timeout=args.timeout, size=tuple(args.size), browser=browser)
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
              "engine_errors": engine_errors, "cases": results}
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"Godot 4.6 web build, headless Chromium (SwiftShader), {args.size[0]}x{args.size[1]},"
          f" {os.path.basename(args.model)}; load average {result['load_average']:.1f}, {result['wall_s']:.0f} s")
    print(tables(results))
    print(f"GPU*: the proposed update (bench_crowd4.gd ProposedCharacter). Goal: GPU at most {GOAL_US:.0f} us"
          f" per character per frame. Engine ERROR lines: {result['engine_errors']} (the glTF import's)")
    prof = profile_lines(results)
    if prof:
        print(prof)


if __name__ == "__main__":
    main()
