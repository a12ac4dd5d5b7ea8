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
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor

from toon25d.cli.argtypes import positive_number, whole_number
from toon25d.cli.errors import UserError
from toon25d.cli.inputs import read_source_and_distance
from toon25d.cli.main import Terminated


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
        if os.path.isdir(o):
            raise UserError(f"{o} is a folder: {m} cannot be written there")
        seen[o] = m
    return outs


def _check_writable(folder):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"output folder {folder} is not writable")


def _remove_stale_temporaries(outputs):
    """Remove what hard-killed writes left in the output folders (only our temporary files whose writer is gone)."""
    from toon25d.runtime.atomic_files import remove_stale_temporaries
    removed = []
    for folder in sorted({os.path.dirname(os.path.abspath(o)) for o in outputs}):
        removed += remove_stale_temporaries(folder)
    if removed:
        print(f"toon25d export: removed {len(removed)} temporary file{'s' if len(removed) > 1 else ''} "
              f"left by interrupted writes: {', '.join(removed)}", file=sys.stderr)


def _attempt(path, output, options, model=None, progress=None, outline_distance=None):
    """Export one model (`model`, or read from `path`): ("written", summary lines) or ("failed", reason).
    A bug is a reason too (its traceback goes to stderr): one model's failure must not hide what
    happened to the others. `outline_distance`: the drawing's, when `model` was imported from one."""
    from toon25d.exporter import WriteError, export_model
    try:
        if model is None:
            model, outline_distance = read_source_and_distance(path)
        report = export_model(model, output, options, progress=progress)
    except WriteError as e:
        return "failed", e.reason
    except UserError as e:
        return "failed", str(e)
    except Exception as e:
        traceback.print_exc()
        return "failed", f"internal error ({type(e).__name__}: {e})"
    report.source = path
    return "written", export_summary(report, outline_distance)


class _Outcomes:
    """What happened to each model, told as it is known, in input order: a written model's two summary
    lines, or one line on why it was not written."""

    def __init__(self, sources, outputs):
        self.sources, self.outputs = sources, outputs
        self.status = [None] * len(sources)

    def told(self, k, status, text):
        from tqdm import tqdm
        self.status[k] = status
        if status == "written":
            tqdm.write(text, file=sys.stdout)
        else:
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
    from toon25d.cli.output_paths import check_not_inputs

    outputs = plan_outputs(args.models, args.output)
    check_not_inputs(outputs, args.models)
    # Validate everything first: an invalid model means nothing is written at all.
    models, distances, bad = [], [], 0
    for path in args.models:
        try:
            model, distance = read_source_and_distance(path)
            models.append(model)
            distances.append(distance)
        except UserError as e:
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
    try:
        if args.jobs == 1 or len(models) == 1:
            _export_here(models, distances, outputs, options, outcomes, quiet)
        else:
            _export_in_workers(args.models, outputs, options, args.jobs, outcomes, quiet)
    except KeyboardInterrupt:
        outcomes.stopped("interrupted")
        raise
    except Terminated:
        outcomes.stopped("terminated")
        raise
    return outcomes.verdict()


def _export_here(models, distances, outputs, options, outcomes, quiet):
    from tqdm import tqdm

    from toon25d.exporter import view_grid
    for k, (model, distance, out, opts) in enumerate(zip(models, distances, outputs, options)):
        cells = view_grid(model, opts.bake.grid).count * len(model.poses)
        with tqdm(total=cells, unit="cell", desc=os.path.basename(outcomes.sources[k]), disable=quiet,
                  leave=False, file=sys.stderr) as bar:
            status, text = _attempt(outcomes.sources[k], out, opts, model=model, progress=bar.update,
                                    outline_distance=distance)
        outcomes.told(k, status, text)


def _worker_pool(workers):
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_start, initargs=(os.getpid(),))


def _export_in_workers(sources, outputs, options, jobs, outcomes, quiet):
    """-j N: N spawned workers; summaries in input order (deterministic logs), each as soon as its
    model and those before it are done. Any exception here (Ctrl-C, SIGTERM) stops the workers first.

    A worker that dies (the kernel's out-of-memory killer, a crash) breaks the whole pool: every
    model not yet done, on any worker, is lost with it, and which one killed its worker cannot be
    told. Each lost model is exported again, one at a time, in a worker of its own: the others are
    written, and only a model whose own worker dies fails (``its worker process died``).
    """
    from concurrent.futures.process import BrokenProcessPool

    from tqdm import tqdm
    jobs_of = list(zip(sources, outputs, options))
    pools = [_worker_pool(min(jobs, len(sources)))]
    broken = False
    try:
        with tqdm(total=len(sources), unit="model", disable=quiet, file=sys.stderr) as bar:
            # Submitted from this (the main) thread, which spawns the workers: their parent-death
            # signal is tied to this thread, which lives as long as the command.
            futures = []
            for job in jobs_of:
                try:
                    future = pools[0].submit(_export_one, job)
                except BrokenProcessPool:  # a worker died already: the rest is exported alone below
                    future = None
                else:
                    future.add_done_callback(lambda f: _count_done(f, bar))
                futures.append(future)
            for k, future in enumerate(futures):
                try:
                    if future is None:
                        raise BrokenProcessPool("not submitted")
                    status, text = _result(future)
                except BrokenProcessPool:
                    broken = True
                    pools.append(_worker_pool(1))
                    try:
                        status, text = _result(pools[-1].submit(_export_one, jobs_of[k]))
                    except BrokenProcessPool:
                        status, text = "failed", "its worker process died"
                    pools[-1].shutdown()
                    bar.update(1)
                outcomes.told(k, status, text)
    except BaseException:
        _stop_workers(pools)
        raise
    for pool in pools:
        pool.shutdown()
    if broken:
        _remove_stale_temporaries(outputs)  # what the dead workers were writing (they are reaped by now)


def _count_done(future, bar):
    """A done future's step of the progress bar; a model lost with a broken pool counts once it is exported again."""
    from concurrent.futures.process import BrokenProcessPool
    if future.cancelled() or not isinstance(future.exception(), BrokenProcessPool):
        bar.update(1)


def _result(future):
    """The future's result, waited for in short steps: a signal that another thread of this process
    took does not wake a wait on a lock, so this thread looks at the pending signals every step."""
    from concurrent.futures import TimeoutError
    while True:
        try:
            return future.result(timeout=0.2)
        except TimeoutError:
            pass


def _stop_workers(pools):
    """Stop every worker now (SIGTERM: a worker removes the file it is writing, then exits) and wait for them."""
    workers = multiprocessing.active_children()
    for p in workers:
        p.terminate()
    deadline = time.monotonic() + 10.0
    for p in workers:
        p.join(max(0.0, deadline - time.monotonic()))
    for p in workers:
        if p.is_alive():
            p.kill()
            p.join(1.0)
    for pool in pools:
        pool.shutdown(wait=False, cancel_futures=True)


# -- in each worker process ---------------------------------------------------------------------

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_busy = False
_stopping = False


class _Stop(BaseException):
    """SIGTERM or SIGINT in a worker while it exports: unwinds the export (removing its temporary file)."""


def _worker_start(parent_pid):
    """A worker's initializer: stop cleanly on SIGTERM (and SIGINT, unless ignored), and die with the parent.

    On Linux the kernel sends the worker SIGTERM when its parent dies, however it dies
    (``prctl(PR_SET_PDEATHSIG)``); the parent may have died before that call, hence the check after
    it. A thread watching the parent pid is the fallback where prctl is missing (or fails).
    """
    signal.signal(signal.SIGTERM, _worker_signal)  # the parent's way to stop a worker, always heard
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:  # ignored when the command ignores it
        signal.signal(signal.SIGINT, _worker_signal)
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="toon25d-parent-watch", daemon=True).start()


def _watch_parent(parent_pid):
    while os.getppid() == parent_pid:
        time.sleep(0.5)
    os.kill(os.getpid(), signal.SIGTERM)  # what the parent-death signal does
    time.sleep(10.0)
    os._exit(128 + signal.SIGTERM)


def _worker_signal(signum, frame):
    global _stopping
    if not _busy:
        os._exit(128 + signum)  # idle: nothing to clean up
    if not _stopping:  # once: a second one (Ctrl-C's SIGINT, then the parent's SIGTERM) would cut the cleanup short
        _stopping = True
        raise _Stop(signum)


def _export_one(job):
    """Worker: export one model; returns ("written", summary line) or ("failed", reason)."""
    global _busy
    try:
        _busy = True
        source, output, options = job
        return _attempt(source, output, options)
    except _Stop as e:
        os._exit(128 + e.args[0])  # the temporary file is removed by now
    finally:
        _busy = False
