"""Benchmark: the preview page (`toon25d preview`) in headless Chromium, on the largest sample.

Run:  .venv/bin/python benchmarks/bench_preview.py [MODEL.toon.json] [--size N] [--loads N] [--json]
      [--gl system] [--write-docs]

Where the gap to static goes (a probe of the same bursts): the morph targets in the vertex shader
(three.js reads them from a texture) about half, the per-frame update and the changed uniforms the
rest; morphing on the CPU instead draws as fast as static, which was not worth leaving the engines'
standard path (morph targets, as every engine plays the file) for.

Goals (the issue's, and the design's 80% bar for a player against static drawing): first frame under 1 s,
player at least 80% of static.
Figures follow the machine's load (printed with them): on a shared machine run it twice.
``--write-docs`` writes them into the docs' block ``bench:preview`` (``bench:preview-system-gl``
with ``--gl system``) of docs/preview.md, through benchmarks/figure_blocks.py.

The page runs in the same `preview_browser` driver the tests use. Frame rate: the page's own
player and scene draw a turntable of 72 views in smooth mode (each frame: `Player.update`, the
scene's nodes, morph weights and colors, and `renderer.render`); the static baseline draws the
same 72 frames' meshes placed and colored once on the CPU (plain three.js meshes, no morph
targets, nothing updated). They run in alternating bursts of 60 frames, each ended by reading one
pixel back (which waits for the draws; Chromium's `gl.finish()` returns before the GPU process is
done), so a shared machine's load hits both alike: FPS is the best burst (and the median),
the fraction the median of back-to-back pairs. Rendering is timed in a loop rather than through
requestAnimationFrame, which headless Chromium paces at 60 Hz.
"""
import argparse
import json
import os
import statistics
import sys
import tempfile

from figure_blocks import conditions, figure, publish, table

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

GOAL_FIRST_FRAME_MS = 1000.0
GOAL_FRACTION = 0.80
SHOWN = "window.toon25d && (toon25d.firstShownMs !== null || toon25d.status === 'error')"

BENCH_JS = """
async ({frames, bursts, views}) => {
  const THREE = await import("three");
  const { staticGroup } = await import("toon25d-scene");
  const app = toon25d.app, renderer = app.renderer, gl = renderer.getContext();
  const ch = app.character, player = app.player, view = app.view;
  const yaws = Array.from({ length: views }, (_, k) => -180 + 360 * k / views);
  const statics = yaws.map((y) => {
    const scene = new THREE.Scene();
    scene.add(staticGroup(ch, player.update(y, 10, 0, 0, "smooth")));
    return scene;
  });
  let k = 0;
  const playerFrame = () => {
    const f = player.update(yaws[k % views], 10, 0, 0, "smooth");
    view.apply(f);
    renderer.render(view.scene, view.camera);
    k++;
  };
  const staticFrame = () => { renderer.render(statics[k % views], view.camera); k++; };
  // Reading a pixel back waits until every queued draw is done (Chromium's gl.finish() does not:
  // the GPU process may still be drawing when it returns).
  const px = new Uint8Array(4);
  const sync = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const burst = (fn) => {
    sync();
    const t0 = performance.now();
    for (let i = 0; i < frames; i++) fn();
    sync();
    return frames / ((performance.now() - t0) / 1000);
  };
  for (let i = 0; i < 2; i++) { burst(playerFrame); burst(staticFrame); } // programs compiled, caches warm
  const out = { player: [], static: [] };
  for (let b = 0; b < bursts; b++) {
    out.player.push(burst(playerFrame));
    out.static.push(burst(staticFrame));
  }
  // The per-frame work before drawing: the table blend and the scene's nodes, weights and colors.
  const n = 2000, t0 = performance.now();
  for (let i = 0; i < n; i++) view.apply(player.update(yaws[i % views] + 0.37, 10, 0, 0, "smooth"));
  out.updateUs = (performance.now() - t0) * 1000 / n;
  app.dirty = true;
  return out;
}
"""


def figures_block(result: dict) -> tuple[str, str]:
    """The docs' figure block of one run: its name (``preview``, or ``preview-system-gl`` for WebGL on
    the system's OpenGL) and its markdown (a table of figure, measured, goal; the conditions)."""

    def ms(x):
        return figure(x, "ms") if x < 1000 else figure(x / 1000, "s")

    def median(d):
        return f" (median {figure(d['median'])})" if d.get("median") is not None else ""

    rows = [("load to first frame shown, `--embed` page, running browser",
             f"median {ms(result['first_frame_ms']['median'])}", "under 1 s"),
            ("the same, first page of a fresh browser", ms(result["cold_first_frame_ms"]), ""),
            ("page (player)", f"{figure(result['player_fps']['best'], 'FPS')}{median(result['player_fps'])}", ""),
            ("three.js, same meshes, static",
             f"{figure(result['static_fps']['best'], 'FPS')}{median(result['static_fps'])}", ""),
            ("player / static", f"{100 * result['fraction']:.0f}%", "at least 80%"),
            ("per-frame update (`Player.update` and the scene)", figure(result["update_us"], "us"), "")]
    gl = "WebGL on SwiftShader (as the tests)" if result["webgl"] == "swiftshader" else \
        "WebGL on the system's OpenGL (ANGLE on Mesa llvmpipe)"
    name = "preview" if result["webgl"] == "swiftshader" else "preview-system-gl"
    return name, "\n".join([table(("figure", "measured", "goal"), rows), "",
                            conditions(result.get("load_average"),
                                       f"{gl}, {result['size']}x{result['size']}, 4x multisampling")])


def main(argv=None):
    from bench_player import largest_sample  # (this folder is on the path when run as a script)
    from preview_browser import Browser, Missing, launch
    from toon25d.preview_server import glb_of, write_page

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", nargs="?", help="a source model or .glb (default: the largest sample)")
    ap.add_argument("--size", type=int, default=512, help="viewport, pixels a side (default 512)")
    ap.add_argument("--loads", type=int, default=7, help="page loads timed (default 7)")
    ap.add_argument("--bursts", type=int, default=12, help="alternating bursts of 60 frames (default 12)")
    ap.add_argument("--gl", choices=("swiftshader", "system"), default="swiftshader",
                    help="WebGL on SwiftShader (as the tests) or on the system's OpenGL (Mesa here)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = ap.parse_args(argv)
    model = args.model or largest_sample()
    result = {"file": os.path.relpath(model), "size": args.size, "load_average": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as folder:
        glb = glb_of(model)
        page_path = os.path.join(folder, "bench.html")
        write_page(glb, page_path, embed=True)
        url = "file://" + page_path + "#ui=0"
        size = (args.size, args.size)
        try:
            cold = Browser(gl=args.gl)  # a fresh browser: its first page also starts SwiftShader
        except Missing as e:
            print(f"bench_preview: {e}", file=sys.stderr)
            return 1
        try:
            page = cold.open(url, size, wait=SHOWN)
            result["cold_first_frame_ms"] = page.eval("toon25d.firstShownMs")
        finally:
            cold.close()
        browser = launch(gl=args.gl)
        try:
            loads = []
            for _ in range(args.loads):
                page = browser.open(url, size, wait=SHOWN)
                loads.append(page.eval("toon25d.firstShownMs"))
                page.close()
            result["first_frame_ms"] = {"median": statistics.median(loads), "best": min(loads), "all": loads}
            page = browser.open(url, size)
            r = page.eval(f"({BENCH_JS})({json.dumps({'frames': 60, 'bursts': args.bursts, 'views': 72})})",
                          timeout=600)
            bad = [m for m in page.log()["console"] if m["type"] in ("error", "warn", "warning")]
            page.close()
        finally:
            browser.close()
    pairs = [p / s for p, s in zip(r["player"], r["static"])]
    result.update({
        "chromium": browser.version, "webgl": args.gl,
        "player_fps": {"best": max(r["player"]), "median": statistics.median(r["player"])},
        "static_fps": {"best": max(r["static"]), "median": statistics.median(r["static"])},
        "fraction": statistics.median(pairs), "update_us": r["updateUs"], "console_problems": len(bad),
    })
    result["met"] = {"first_frame_under_1s": result["first_frame_ms"]["median"] < GOAL_FIRST_FRAME_MS,
                     "player_at_least_80pct_of_static": result["fraction"] >= GOAL_FRACTION}
    if args.write_docs:
        name, body = figures_block(result)
        print(f"bench:{name} written to {', '.join(publish(name, body)) or 'no file (unchanged)'}", file=sys.stderr)
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        ff = result["first_frame_ms"]
        print(f"{result['file']} at {args.size}x{args.size}, {result['chromium']}, WebGL on {result['webgl']}, "
              f"load average {result['load_average']:.1f}")
        print(f"load to first frame: median {ff['median']:.0f} ms, best {ff['best']:.0f} ms "
              f"(first page of a fresh browser {result['cold_first_frame_ms']:.0f} ms)   goal < 1000 ms")
        print(f"page player: {result['player_fps']['best']:.0f} FPS (median {result['player_fps']['median']:.0f})")
        print(f"three.js static, same meshes: {result['static_fps']['best']:.0f} FPS "
              f"(median {result['static_fps']['median']:.0f})")
        print(f"player / static: {100 * result['fraction']:.0f}%   goal >= 80%")
        print(f"per-frame update (Player.update and the scene): {result['update_us']:.1f} us")
        if bad:
            print(f"console: {len(bad)} errors or warnings: {bad[:3]}")
    return 0 if all(result["met"].values()) else 2


if __name__ == "__main__":
    sys.exit(main())
