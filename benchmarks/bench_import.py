"""Benchmark: drawings in and out, on a drawing the size of the largest sample (goal: under 2 s).

Run:  .venv/bin/python benchmarks/bench_import.py [--repeat 5] [--json] [--write-docs]

It measures, best and median of --repeat runs each:

* ``export-svg`` of the largest sample (parade: 27 parts, 8 key views) to bytes;
* ``import`` of that drawing back to a validated model (it carries its meshes and
  vertices, so this is reading, checking and validating);
* ``import`` of the same drawing with every ``data-toon25d-*`` mesh attribute
  stripped, so every part is meshed and every view matched from the outlines alone
  (what a drawing made by hand costs at that size);
* ``import`` of the hand-made sample drawing (pebble: 15 parts, 4 views);
* ``import`` of the parade drawing with every part outlined, as cartoonists draw (issue 20):
  each of its 216 shapes given a dark stroke of 1/100 of the character's height (3.9 units on
  its 394-unit height, as a 2-3 px outline on a 250 px character) with round joins, with the
  kept meshes and from the outlines alone. ``stroked_line_art_warnings`` counts the import's warnings that name strokes
  (one, "strokes are not drawn", while line art is not built: those figures are of an import
  that drops the outlines).

``--write-docs`` writes the figures (the best runs) into the docs' block ``bench:import``
(README.md), through benchmarks/figure_blocks.py.
"""
import argparse
import json
import os
import re
import statistics
import sys
import time

from figure_blocks import conditions, figure, publish, table

from toon25d.authoring import import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.core import read_model

HERE = os.path.dirname(os.path.abspath(__file__))
# The outline's width as a share of the character's height: 3.9 units on parade's 394, as the 2-3 px
# outline of a drawing some 250 px tall (issue 20's frog).
STROKE_SHARE = 0.01
STROKE_COLOR = "#1f2d16"
REPO = os.path.dirname(HERE)


def figures_block(best: dict, extra: dict, repeat: int) -> str:
    """The docs' block ``bench:import`` of one run (best times): a table of figure, measured, goal,
    then the conditions."""

    def s(key):
        return figure(best[key], "s")

    rows = [(f"export-svg of parade ({extra['parade_parts']} parts, {extra['parade_views']} views)",
             f"{s('export_svg_parade_s')} ({figure(extra['parade_svg_bytes'] / 1e6, 'MB')} of SVG)", ""),
            ("import of that drawing, its meshes kept", s("import_parade_kept_meshes_s"), "under 2 s"),
            ("import of that drawing, every part outlined, meshes kept", s("import_parade_stroked_kept_meshes_s"),
             "under 2 s"),
            ("import from its outlines alone (meshes stripped)", s("import_parade_outlines_only_s"), "under 2 s"),
            ("import from its outlines alone, every part outlined", s("import_parade_stroked_outlines_only_s"),
             "under 2 s"),
            ("import of pebble (hand drawn)", f"{s('import_pebble_s')} ({extra['pebble_triangles']:,} triangles)", "")]
    return "\n".join([table(("figure", "measured", "goal"), rows), "",
                      conditions(extra.get("load_average"), f"best of {repeat}")])


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, min(times), statistics.median(times)


def stroked(data, width):
    """The drawing with every part's shape outlined: a stroke of `width` user units, round joins."""
    extra = f";stroke:{STROKE_COLOR};stroke-width:{width:.4g};stroke-linejoin:round".encode()
    return re.sub(rb'(<path [^>]*?style="[^"]*)"', lambda m: m.group(1) + extra + b'"', data)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--write-docs", action="store_true", help="write the figures into the docs' block")
    args = parser.parse_args(argv)
    model = read_model(os.path.join(REPO, "samples", "parade.toon.json"))
    data, svg_best, svg_med = timed(lambda: export_svg(model), args.repeat)
    result, imp_best, imp_med = timed(lambda: import_drawing(data), args.repeat)
    bare = re.sub(rb' data-toon25d-(mesh|vertices)="[^"]*"', b"", data)
    bare_result, bare_best, bare_med = timed(lambda: import_drawing(bare), max(1, args.repeat // 2))
    pebble = os.path.join(REPO, "samples", "drawings", "pebble.svg")
    peb, peb_best, peb_med = timed(lambda: import_drawing(pebble), max(1, args.repeat // 2))
    lined = stroked(data, STROKE_SHARE * model.height)
    lined_bare = stroked(bare, STROKE_SHARE * model.height)
    lined_result, lined_best, lined_med = timed(lambda: import_drawing(lined), max(1, args.repeat // 2))
    _, lined_bare_best, lined_bare_med = timed(lambda: import_drawing(lined_bare), max(1, args.repeat // 2))
    rows = {
        "export_svg_parade_s": (svg_best, svg_med),
        "import_parade_kept_meshes_s": (imp_best, imp_med),
        "import_parade_outlines_only_s": (bare_best, bare_med),
        "import_pebble_s": (peb_best, peb_med),
        "import_parade_stroked_kept_meshes_s": (lined_best, lined_med),
        "import_parade_stroked_outlines_only_s": (lined_bare_best, lined_bare_med),
    }
    extra = {
        "parade_svg_bytes": len(data),
        "parade_parts": len(result.model.parts),
        "parade_views": len(result.model.key_views),
        "outlines_only_triangles": sum(len(p.triangles) for p in bare_result.model.parts),
        "outlines_only_outline_distance": bare_result.outline_distance,
        "pebble_triangles": sum(len(p.triangles) for p in peb.model.parts),
        "pebble_outline_distance": peb.outline_distance,
        "stroked_shapes": lined.count(b"stroke:" + STROKE_COLOR.encode()),
        "stroked_line_art_warnings": sum("stroke" in w for w in lined_result.warnings),
        "load_average": os.getloadavg()[0],
    }
    if args.write_docs:
        block = figures_block({k: b for k, (b, _) in rows.items()}, extra, args.repeat)
        print(f"bench:import written to {', '.join(publish('import', block)) or 'no file (unchanged)'}",
              file=sys.stderr)
    if args.json:
        print(json.dumps({**{k: {"best": b, "median": m} for k, (b, m) in rows.items()}, **extra}, indent=1))
        return 0
    for name, (best, med) in rows.items():
        print(f"{name:<34} best {best:7.3f} s   median {med:7.3f} s")
    for name, value in extra.items():
        print(f"{name:<34} {value}")
    print("goal: a drawing of the largest sample's size imported in under 2 s "
          f"({'met' if imp_best < 2 else 'NOT met'} with kept meshes, "
          f"{'met' if bare_best < 2 else 'NOT met'} from outlines alone; with every part outlined "
          f"{'met' if lined_best < 2 else 'NOT met'} with kept meshes, "
          f"{'met' if lined_bare_best < 2 else 'NOT met'} from outlines alone)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
