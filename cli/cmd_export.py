"""`toon25d export MODEL... -o OUT`: bake models into glTF 2.0 `.glb` files (DESIGN 6 and 7).

OUT is a `.glb` path for one model, or an existing folder for any number (each
model becomes ``OUT/<name>.glb``, the name being the source file's without
``.toon.json``). Every model is validated before anything is baked: if one is
invalid its located problems are printed, nothing is written and the exit status
is 1. Files are written atomically. One summary line per model on stdout; a
progress bar on stderr when it is a terminal.
"""
import argparse
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor

from toon25d.argtypes import positive_number, whole_number
from toon25d.errors import UserError
from toon25d.inputs import read_source


def _step(text):
    from toon25d.exporter import GridOptions
    try:
        value = float(text)
        GridOptions(step=value)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e).replace("view_grid: ", "")) from None
    return value


_count = whole_number(0)


_jobs = whole_number(1)


def _hide_threshold(text):
    """``0.5`` (every part) or ``eye_l=0.5`` -> (part name or None, alpha)."""
    name, _, value = text.rpartition("=")
    try:
        alpha = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected ALPHA or PART=ALPHA, got {text!r}") from None
    if not 0.0 <= alpha < 1.0:
        raise argparse.ArgumentTypeError(f"the alpha must be at least 0 and under 1, got {value}")
    if _ and not name:
        raise argparse.ArgumentTypeError(f"a part name is missing before '=' in {text!r}")
    return (name or None, alpha)


def add_parser(sub):
    p = sub.add_parser("export", help="bake models into glTF 2.0 .glb files for players and game engines",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("models", nargs="+", metavar="MODEL", help="source models (*.toon.json) or SVG drawings")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="a .glb file (one model) or an existing folder")
    p.add_argument("--step", type=_step, default=10.0, metavar="DEG",
                   help="degrees between grid cells on every axis; must divide 180 (default 10)")
    p.add_argument("--roll", choices=("auto", "on", "off"), default="auto",
                   help="bake a roll axis: auto = when a key view has a nonzero roll (default auto)")
    p.add_argument("--tolerance", type=positive_number, default=1e-3, metavar="FRACTION",
                   help="fidelity target for every vertex at every cell, as a fraction of the model height (default 0.001)")
    p.add_argument("--max-correctives", type=_count, default=8, metavar="N",
                   help="cap on corrective morph targets per part (default 8)")
    p.add_argument("--scale", type=positive_number, default=None,
                   help="scene units per model unit (default: the base-view height becomes 1.0)")
    p.add_argument("--no-color-channels", action="store_true",
                   help="leave out the KHR_animation_pointer color channels (the color table stays)")
    p.add_argument("--hide-threshold", action="append", type=_hide_threshold, default=[], metavar="[PART=]ALPHA",
                   help="parts cut out instead of fading: hidden at or under ALPHA, shown at full opacity above; "
                        "ALPHA alone applies to every part, PART=ALPHA to one (repeatable)")
    p.add_argument("-j", "--jobs", type=_jobs, default=1, metavar="N", help="models exported in parallel (default 1)")
    p.set_defaults(run=run)


def export_options(args, part_names=None):
    """The library options for parsed arguments; `part_names`: the model's, to keep only its own
    per-part hide thresholds (a batch may name parts that only some of its models have)."""
    from toon25d.exporter import BakeOptions, ExportOptions, GlbOptions, GridOptions, MorphBasisOptions
    every = [alpha for name, alpha in args.hide_threshold if name is None]
    parts = tuple((name, alpha) for name, alpha in args.hide_threshold
                  if name is not None and (part_names is None or name in part_names))
    return ExportOptions(
        bake=BakeOptions(grid=GridOptions(step=args.step, roll=args.roll),
                         basis=MorphBasisOptions(tolerance=args.tolerance, max_correctives=args.max_correctives),
                         scale=args.scale, hide_threshold=every[-1] if every else None, part_hide_thresholds=parts),
        glb=GlbOptions(color_channels=not args.no_color_channels))


def _check_hide_parts(args, models):
    """A PART=ALPHA naming a part that no model has is a typo: say so before any bake."""
    known = {p.name for m in models for p in m.parts}
    for name, _ in args.hide_threshold:
        if name is not None and name not in known:
            import difflib
            close = difflib.get_close_matches(name, sorted(known), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise UserError(f"--hide-threshold {name}=...: no model has a part named {name!r}{hint}")


def output_name(path):
    """``samples/mouse.toon.json`` -> ``mouse.glb``."""
    base = os.path.basename(path)
    for suffix in (".toon.json", ".json", ".svg"):
        if base.endswith(suffix) and len(base) > len(suffix):
            return base[: -len(suffix)] + ".glb"
    return base + ".glb"


def plan_outputs(models, output):
    """Where each model goes; raises UserError for an unusable OUT."""
    if output.lower().endswith(".glb") and not os.path.isdir(output):
        if len(models) != 1:
            raise UserError(f"-o {output} is one file but there are {len(models)} models: give an existing folder")
        folder = os.path.dirname(os.path.abspath(output))
        if not os.path.isdir(folder):
            raise UserError(f"output folder {folder} does not exist")
        _check_writable(folder)
        return [output]
    if not os.path.isdir(output):
        if os.path.exists(output):
            raise UserError(f"-o {output} is not a folder (give a .glb name for one model, or a folder)")
        raise UserError(f"output folder {output} does not exist")
    _check_writable(output)
    outs = [os.path.join(output, output_name(m)) for m in models]
    seen = {}
    for m, o in zip(models, outs):
        if o in seen:
            raise UserError(f"{seen[o]} and {m} would both be written to {o}")
        seen[o] = m
    return outs


def _check_writable(folder):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"output folder {folder} is not writable")


def _export_one(job):
    """Worker: export one model; returns ('ok', report dict) or ('error', message)."""
    from toon25d.exporter import WriteError, export_model
    source, output, options = job
    try:
        report = export_model(read_source(source), output, options)
    except WriteError as e:
        return "error", str(e).replace("write_atomic: ", "").replace("export: ", "")
    except UserError as e:
        return "error", str(e)
    report.source = source
    return "ok", report.summary()


def run(args):
    from tqdm import tqdm

    from toon25d.exporter import WriteError, export_model

    outputs = plan_outputs(args.models, args.output)
    options = export_options(args)
    # Validate everything first: an invalid model means nothing is written at all.
    models, bad = [], 0
    for path in args.models:
        try:
            models.append(read_source(path))
        except UserError as e:
            bad += 1
            print(e)
    if bad:
        print(f"toon25d export: {bad} invalid model{'s' if bad > 1 else ''}; nothing written", file=sys.stderr)
        return 1

    _check_hide_parts(args, models)
    quiet = not sys.stderr.isatty()
    failed = 0
    if args.jobs == 1 or len(models) == 1:
        for model, path, out in zip(models, args.models, outputs):
            from toon25d.exporter import view_grid
            cells = view_grid(model, options.bake.grid).count * len(model.poses)
            with tqdm(total=cells, unit="cell", desc=os.path.basename(path), disable=quiet, leave=False,
                      file=sys.stderr) as bar:
                try:
                    report = export_model(model, out, export_options(args, {p.name for p in model.parts}),
                                          progress=bar.update)
                except WriteError as e:
                    raise UserError(str(e).replace("write_atomic: ", "").replace("export: ", "")) from None
            report.source = path
            print(report.summary(), flush=True)
        return 0

    ctx = multiprocessing.get_context("spawn")
    jobs = [(path, out, export_options(args, {p.name for p in model.parts}))
            for path, out, model in zip(args.models, outputs, models)]
    with ProcessPoolExecutor(max_workers=min(args.jobs, len(jobs)), mp_context=ctx) as pool, \
            tqdm(total=len(jobs), unit="model", disable=quiet, file=sys.stderr) as bar:
        futures = [pool.submit(_export_one, job) for job in jobs]
        for future in futures:
            future.add_done_callback(lambda _: bar.update(1))
        # Summaries in input order (deterministic logs), each as soon as its model and those before are done.
        for future in futures:
            status, text = future.result()
            if status == "ok":
                bar.write(text, file=sys.stdout)
            else:
                failed += 1
                bar.write(f"toon25d export: {text}", file=sys.stderr)
    return 1 if failed else 0
