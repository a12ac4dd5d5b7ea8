"""`toon25d export MODEL... -o OUT`: bake models into glTF 2.0 `.glb` files (docs/file-format.md).

OUT is a `.glb` path for one model, or an existing folder for any number (each model becomes
OUT/<name>.glb, the name being the source file's without .toon.json). Every model is validated
before anything is baked: if one is invalid its located problems are printed, nothing is written and
the exit status is 1. Then the models are baked and written one by one (or, with -j N, by N worker
processes); one that fails, in its bake or in its write (a full disk, say), does not stop the
others, even one that kills its worker process (the models lost with the worker are exported again,
each in a worker of its own). stdout tells each model, in input order: once OUT is written, SRC -> OUT:
its size and how close it plays to the drawing, in pixels on a character 1000 px tall, then an
indented line of figures (cells, parts, morph targets, errors, seconds); or SRC -> OUT: failed, not
written: REASON. If any
failed, stderr says each reason and how many failed, and the exit status is 1; the files of the
models that did not fail stay, being whole, valid files, each the same as an export of its own would
write. Files are written atomically: OUT is whole or as it was. A progress bar on stderr when it is
a terminal.

Ctrl-C (status 130) and SIGTERM (status 143) stop the export: the file being written is removed, the
workers stop, each model not yet written gets a line SRC -> OUT: not written (interrupted or
terminated), and the files already written stay. The workers die with the command even when it is
killed outright (kill -9). The temporary file of a write is .<name>.glb.toon25d-<pid>-<12 hex
digits>.tmp next to its target; only a hard kill can leave one behind, and the next export into that
folder removes it once its writer is gone, and nothing else.
"""
import argparse
import os
import sys

from toon25d.cli.advice import advised
from toon25d.cli.argtypes import positive_number, whole_number
from toon25d.cli.errors import Terminated, UserError
from toon25d.cli.output_paths import check_not_inputs
from toon25d.core.closest_name import closest_name
from toon25d.file_names import model_stem


def _step(text):
    from toon25d.exporter import GridOptions
    from toon25d.exporter.view_grid import GridOptionError
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"step must be a number of degrees, got {text!r}") from None
    try:
        GridOptions(step=value)
    except GridOptionError as e:
        raise argparse.ArgumentTypeError(e.reason) from None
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


# The summary's first line gives distances in pixels on a character drawn this tall: an artist's unit,
# in which the default tolerance (0.1% of the height) is one pixel.
SUMMARY_HEIGHT_PX = 1000


def export_summary(report, outline_distance=None):
    """What `toon25d export` prints for a written file: two lines.

    The first is the artist's: the file, its size, and how close it plays to the drawing, in
    pixels on a character 1000 px tall (`SUMMARY_HEIGHT_PX`): for a drawing, how far the meshes
    stray from its outlines (the import's outline distance), then how far any view checked is from
    the model (the larger of the error at the baked cells and between them, in smooth mode). The
    second, indented, has the engineering figures (`ExportReport.summary` after its ``SRC -> OUT:``).

    Parameters
    ----------
    report : toon25d.exporter.ExportReport
    outline_distance : float or None
        A fraction of the height; None for a source model (no drawing to compare with).

    Returns
    -------
    str
        ``pebble.svg -> pebble.glb: 0.86 MB; on a character 1000 px tall, outlines within 2.3 px of the
        drawing, every view checked within 4.1 px of the model`` and ``  684 cells, 15 parts, ...``.
    """
    head = f"{report.source} -> {report.output}: "
    worst = report.max_error
    if report.between_cells:
        worst = max(worst, float(report.between_cells["maxError"]))
    close = f"every view checked within {_pixels(worst)} of the model"
    if outline_distance is not None:
        close = f"outlines within {_pixels(outline_distance)} of the drawing, {close}"
    flag = "" if report.met else f" (over the {100 * report.tolerance:.3g}% tolerance)"
    figures = report.summary()
    figures = figures[len(head):] if figures.startswith(head) else figures
    return (f"{head}{report.size / 1e6:.2f} MB; on a character {SUMMARY_HEIGHT_PX} px tall, {close}{flag}\n"
            f"  {figures}")


def _pixels(fraction):
    """A fraction of the height as pixels on a `SUMMARY_HEIGHT_PX` tall character: ``0.8 px``, ``12 px``."""
    px = fraction * SUMMARY_HEIGHT_PX
    return f"{px:.1f} px" if px < 10 else f"{px:.0f} px"


def _paragraph(k):
    return __doc__.split("\n\n")[k].replace("\n", " ")


def add_parser(sub):
    p = sub.add_parser("export", help="bake models into glTF 2.0 .glb files for players and game engines",
                       description=_paragraph(1), epilog=_paragraph(2))
    p.add_argument("models", nargs="+", metavar="MODEL", help="source models (*.toon.json) or SVG drawings")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="a .glb file (one model) or an existing folder")
    p.add_argument("--step", type=_step, default=10.0, metavar="DEG",
                   help="degrees between grid cells on every axis; must divide 180 (default 10)")
    p.add_argument("--roll", choices=("auto", "on", "off"), default="auto",
                   help="bake a roll axis: auto = when a key view has a nonzero roll (default auto)")
    p.add_argument("--refine", choices=("auto", "off"), default="auto",
                   help="auto (default): extra grid nodes where smooth mode would be over 1%% of the height off "
                        "between cells (limited mode keeps --step); off: every interval --step")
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
    from toon25d.exporter.grid_refine import RefineOptions
    every = [alpha for name, alpha in args.hide_threshold if name is None]
    parts = tuple((name, alpha) for name, alpha in args.hide_threshold
                  if name is not None and (part_names is None or name in part_names))
    return ExportOptions(
        bake=BakeOptions(grid=GridOptions(step=args.step, roll=args.roll),
                         basis=MorphBasisOptions(tolerance=args.tolerance, max_correctives=args.max_correctives),
                         scale=args.scale, hide_threshold=every[-1] if every else None, part_hide_thresholds=parts,
                         refine=RefineOptions(enabled=args.refine == "auto")),
        glb=GlbOptions(color_channels=not args.no_color_channels))


def _check_hide_parts(args, models):
    """A PART=ALPHA naming a part that no model has is a typo: say so before any bake."""
    known = {p.name for m in models for p in m.parts}
    for name, _ in args.hide_threshold:
        if name is not None and name not in known:
            close = closest_name(name, sorted(known))
            hint = f" (did you mean {close!r}?)" if close is not None else ""
            raise UserError(f"--hide-threshold {name}=...: no model has a part named {name!r}{hint}")


def output_name(path):
    """``samples/mouse.toon.json`` -> ``mouse.glb``."""
    return model_stem(path) + ".glb"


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
        if os.path.isdir(o):
            raise UserError(f"{o} is a folder: {m} cannot be written there")
        seen[o] = m
    return outs


def _check_writable(folder):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"output folder {folder} is not writable")


def _remove_stale_temporaries(outputs):
    """Remove what hard-killed writes left in the output folders, and say so."""
    from toon25d.batch_export import remove_stale_temporaries_of
    _tell_removed(remove_stale_temporaries_of(outputs))


def _tell_removed(removed):
    if removed:
        print(f"toon25d export: removed {len(removed)} temporary file{'s' if len(removed) > 1 else ''} "
              f"left by interrupted writes: {', '.join(removed)}", file=sys.stderr)


class _Outcomes:
    """What happened to each model, told as it is known, in input order: a written model's two summary
    lines, or one line on why it was not written."""

    def __init__(self, sources, outputs):
        self.sources, self.outputs = sources, outputs
        self.status = [None] * len(sources)

    def told(self, k, outcome):
        from tqdm import tqdm
        self.status[k] = "written" if outcome.written else "failed"
        if outcome.written:
            tqdm.write(export_summary(outcome.report, outcome.outline_distance), file=sys.stdout)
        else:
            text = advised(outcome.reason)  # a bake limit's advice in flags, by its code
            tqdm.write(f"{self.sources[k]} -> {self.outputs[k]}: failed, not written: {text}", file=sys.stdout)
            tqdm.write(f"toon25d export: {self.sources[k]}: {text}", file=sys.stderr)
        sys.stdout.flush()

    def stopped(self, how):
        """The models that an interruption left unwritten."""
        try:
            for k, status in enumerate(self.status):
                if status is None:
                    print(f"{self.sources[k]} -> {self.outputs[k]}: not written ({how})")
            sys.stdout.flush()
        except OSError:
            pass

    def verdict(self):
        """The exit status; with several models, a line on what failed and what stays."""
        failed = [k for k, s in enumerate(self.status) if s != "written"]
        written = [self.outputs[k] for k, s in enumerate(self.status) if s == "written"]
        if failed and len(self.status) > 1:
            if not written:
                kept = "none was written"
            elif len(written) == 1:
                kept = f"the other one was written and is kept (a whole file): {written[0]}"
            else:
                kept = f"the {len(written)} others were written and are kept (whole files): {', '.join(written)}"
            print(f"toon25d export: {len(failed)} of {len(self.status)} models failed; {kept}", file=sys.stderr)
        return 1 if failed else 0


def run(args):
    from toon25d.batch_export import ExportJob, export_batch
    from toon25d.errors import InputError
    from toon25d.source_files import read_source_and_distance

    outputs = plan_outputs(args.models, args.output)
    check_not_inputs(outputs, args.models)
    # Validate everything first: an invalid model means nothing is written at all.
    models, distances, bad = [], [], 0
    for path in args.models:
        try:
            model, distance = read_source_and_distance(path, advise=advised)
            models.append(model)
            distances.append(distance)
        except InputError as e:
            bad += 1
            print(e)
    if bad:
        print(f"toon25d export: {bad} invalid model{'s' if bad > 1 else ''}; nothing written", file=sys.stderr)
        return 1

    _check_hide_parts(args, models)
    _remove_stale_temporaries(outputs)
    options = [export_options(args, {p.name for p in model.parts}) for model in models]
    outcomes = _Outcomes(args.models, outputs)
    quiet = not sys.stderr.isatty()
    jobs = [ExportJob(source, output, opts) for source, output, opts in zip(args.models, outputs, options)]
    try:
        _tell_removed(export_batch(jobs, outcomes.told, workers=args.jobs, models=models, outline_distances=distances,
                                   show_progress=not quiet, advise=advised))
    except KeyboardInterrupt:
        outcomes.stopped("interrupted")
        raise
    except Terminated:
        outcomes.stopped("terminated")
        raise
    return outcomes.verdict()
