"""Benchmark: the editor on the largest sample (goals: Calc under 150 ms, a vertex drag redrawn at 30+ FPS).

Run:  .venv/bin/python benchmarks/bench_editor.py [--repeat 10] [--size 512] [--json] [--write-docs]

It measures on parade (27 parts, 8 key views, 5,728 triangles):

* Calc after an edit: a part moved in one key view, then the exact solver
  re-solved (`EditSession.solver`: every part's factored ARAP system kept
  except the edited part's when its base view changed) and evaluated at a
  three-quarter view; median and worst of --repeat edits, for an edit in a
  side view and one in the base view (whose part must be factored again);
* the first Calc of a freshly opened model (everything factored);
* a vertex drag: each step is one ARAP solve of the dragged part plus a full
  redraw of the editor's frame (parts, outline, vertices) into a 512x512
  offscreen framebuffer on the same GL code as the window, read back so the
  GPU work is counted; frames per second over 120 drag steps.

Calc is fast for two reasons: the factored ARAP systems and the decomposed key shapes of every
part the edit did not touch are kept, and the editor's solver factors with sparse LU (a dense
Cholesky through the multi-threaded BLAS is slow on a busy 2-core machine).

``--write-docs`` writes the figures into the docs' block ``bench:editor`` (README.md), through
benchmarks/figure_blocks.py.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
from figure_blocks import conditions, figure, publish, table

from toon25d.authoring.edit_canvas import EditCanvas
from toon25d.authoring.edit_session import EditSession
from toon25d.authoring.editor_controls import EditorControls
from toon25d.authoring.vertex_drag import drag_vertex_precompute
from toon25d.core import euler_to_matrix

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def figures_block(out: dict) -> str:
    """The docs' block ``bench:editor`` of one run: a table of figure, measured, goal, then the conditions."""

    def ms(d):
        return f"median {figure(d['median'], 'ms')}, worst {figure(d['worst'], 'ms')}"

    rows = [("open and first Calc (everything factored)", figure(out["open_and_first_calc_ms"], "ms"), ""),
            ("Calc after an edit in a side view", ms(out["calc_side_view_edit_ms"]), "under 150 ms"),
            ("Calc after an edit in the base view", ms(out["calc_base_view_edit_ms"]), "under 150 ms"),
            (f"vertex drag redraw ({out['drag_part']}, {out['drag_part_triangles']} triangles),"
             f" {out['size']}x{out['size']}", figure(out["drag_fps"], "FPS"), "at least 30")]
    return "\n".join([table(("figure", "measured", "goal"), rows), "",
                      conditions(out.get("load_average"), "parade, Mesa llvmpipe")])


def calc_times(session, view, part, repeat):
    R = euler_to_matrix(35.0, 15.0, 0.0)[None]
    times = []
    for k in range(repeat):
        session.transform_part(0, view, part, translate=(0.1 * (-1) ** k, 0.0))
        t = time.perf_counter()
        session.solver().evaluate(R)
        times.append(1000.0 * (time.perf_counter() - t))
    return times


def drag_fps(session, size, steps):
    from toon25d.runtime import headless_context

    controls = EditorControls(session, size=(size, size))
    j = session.view_index(0, "right")
    controls.camera.set_view(90.0, 0.0, 0.0)
    i = max(range(len(session.parts)), key=lambda k: len(session.parts[k].triangles))
    controls.selected = i
    ctx = headless_context()
    fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((size, size), 4)])
    fbo.use()
    canvas = EditCanvas(ctx)
    drag = drag_vertex_precompute(session, 0, j, i, 0)
    controls._drag = drag
    start = session.entry(0, j, i).vertices[0]
    scale = float(np.ptp(session.entry(0, j, i).vertices, axis=0).max())
    canvas.draw(controls, (size, size))
    fbo.read(components=3)
    t = time.perf_counter()
    for k in range(steps):
        a = 2 * np.pi * k / steps
        drag.move(start + 0.05 * scale * np.array([np.cos(a), np.sin(a)]))
        canvas.draw(controls, (size, size))
        fbo.read(components=3)
    seconds = time.perf_counter() - t
    return steps / seconds, session.parts[i].name, len(session.parts[i].triangles)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=10)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = parser.parse_args(argv)
    with open(os.path.join(REPO, "samples", "parade.toon.json"), "rb") as f:
        doc = json.loads(f.read())
    t = time.perf_counter()
    session = EditSession(doc, "parade")
    session.solver().evaluate(euler_to_matrix(35.0, 15.0, 0.0)[None])
    first = 1000.0 * (time.perf_counter() - t)
    side = calc_times(session, session.view_index(0, "right"), 0, args.repeat)
    base = calc_times(session, session.base_index, 0, args.repeat)
    fps, part, triangles = drag_fps(EditSession(doc, "parade"), args.size, 120)
    out = {
        "open_and_first_calc_ms": first,
        "calc_side_view_edit_ms": {"median": statistics.median(side), "worst": max(side)},
        "calc_base_view_edit_ms": {"median": statistics.median(base), "worst": max(base)},
        "drag_fps": fps, "drag_part": part, "drag_part_triangles": triangles, "size": args.size,
        "load_average": os.getloadavg()[0],
    }
    if args.write_docs:
        print(f"bench:editor written to {', '.join(publish('editor', figures_block(out))) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"open + first Calc                 {first:8.1f} ms")
    print(f"Calc after a side-view edit       median {statistics.median(side):6.1f} ms, worst {max(side):6.1f} ms"
          f"   goal < 150 ms")
    print(f"Calc after a base-view edit       median {statistics.median(base):6.1f} ms, worst {max(base):6.1f} ms"
          f"   goal < 150 ms")
    print(f"vertex drag ({part}, {triangles} triangles) at {args.size}x{args.size}: {fps:6.1f} FPS   goal >= 30")
    print(f"load average {out['load_average']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
