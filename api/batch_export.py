"""Exporting many models at once, here or in worker processes, without one failure hiding the rest.

`export_batch` bakes and writes each job's model (a source model, a drawing, or a `Model` already
read), in this process or in ``workers`` spawned worker processes, and tells each job's outcome
as it is known, in job order. One that fails, in its bake or in its write (a full disk, say), does
not stop the others, even one that kills its worker process: the jobs lost with a broken pool
are exported again, each in a worker of its own, so only a job whose own worker dies fails.

Stopping: any exception while it runs (Ctrl-C's KeyboardInterrupt, the command line's SIGTERM
exception) stops the workers first: SIGTERM makes a busy worker remove the file it is writing,
then exit. The workers die with their parent even when it is killed outright
(``prctl(PR_SET_PDEATHSIG)`` on Linux, a thread watching the parent elsewhere).
"""
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

from tqdm import tqdm

from toon25d.errors import InputError
from toon25d.exporter import ExportOptions, ExportReport, WriteError, export_model, view_grid
from toon25d.runtime.atomic_files import remove_stale_temporaries
from toon25d.source_files import read_source_and_distance


@dataclass(frozen=True)
class ExportJob:
    """One model to export: its source file, where it goes, and how.

    Attributes
    ----------
    source : str
        A source model (``*.toon.json``) or an SVG drawing; also the report's ``source``.
    output : str
        The ``.glb`` path written (atomically).
    options : toon25d.exporter.ExportOptions
    """

    source: str
    output: str
    options: ExportOptions


@dataclass(frozen=True)
class ExportOutcome:
    """What happened to one job.

    Attributes
    ----------
    written : bool
    report : toon25d.exporter.ExportReport or None
        The export's report, when written.
    outline_distance : float or None
        For a drawing, how far its meshes stray from its outlines (a fraction of the height).
    reason : str
        Why it was not written (empty when written).
    """

    written: bool
    report: Optional[ExportReport] = None
    outline_distance: Optional[float] = None
    reason: str = ""


def export_batch(jobs: Sequence[ExportJob], on_outcome: Callable[[int, ExportOutcome], None], workers: int = 1,
                 models: Optional[Sequence] = None, outline_distances: Optional[Sequence[Optional[float]]] = None,
                 show_progress: bool = False, advise: Optional[Callable] = None) -> list:
    """Export every job, telling ``on_outcome(k, outcome)`` for each in job order.

    Parameters
    ----------
    jobs : sequence of ExportJob
    on_outcome : callable
        Called once per job, in order, as soon as the job and those before it are done.
    workers : int
        1 (default) exports here, one after the other; more spawns that many worker processes
        (each reads its source again, so ``models`` is used only here).
    models : sequence of toon25d.core.Model, optional
        The jobs' models already read (their sources are then not read again here).
    outline_distances : sequence of float or None, optional
        With ``models``: each drawing's outline distance, carried into its outcome.
    show_progress : bool
        A progress bar on stderr (cells of each model here, models in workers).
    advise : callable, optional
        How a drawing's problems and warnings are worded (`toon25d.source_files.read_source`); a
        module-level function, as it goes to the workers.

    Returns
    -------
    removed : list of str
        The temporary files that dead workers left and that were removed afterwards (usually none).
    """
    if workers < 1:
        raise ValueError(f"export_batch: workers must be at least 1, got {workers}")
    if workers == 1 or len(jobs) == 1:
        _export_here(jobs, on_outcome, models, outline_distances, show_progress, advise)
        return []
    return _export_in_workers(jobs, on_outcome, workers, show_progress, advise)


def remove_stale_temporaries_of(outputs: Sequence[str]) -> list:
    """Remove what hard-killed writes left in the output folders: only toon25d's temporary files
    whose writer process is gone. Returns the removed names."""
    removed = []
    for folder in sorted({os.path.dirname(os.path.abspath(o)) for o in outputs}):
        removed += remove_stale_temporaries(folder)
    return removed


def _attempt(job, model=None, progress=None, outline_distance=None, advise=None):
    """Export one job (`model`, or read from its source): an `ExportOutcome`. A bug is a reason too
    (its traceback goes to stderr): one model's failure must not hide what happened to the others."""
    try:
        if model is None:
            model, outline_distance = (read_source_and_distance(job.source) if advise is None
                                       else read_source_and_distance(job.source, advise=advise))
        report = export_model(model, job.output, job.options, progress=progress)
    except WriteError as e:
        return ExportOutcome(False, reason=e.reason)
    except InputError as e:
        return ExportOutcome(False, reason=str(e))
    except Exception as e:  # noqa: BLE001  one model's bug must not hide what happened to the others
        traceback.print_exc()
        return ExportOutcome(False, reason=f"internal error ({type(e).__name__}: {e})")
    report.source = job.source
    return ExportOutcome(True, report=report, outline_distance=outline_distance)


def _export_here(jobs, on_outcome, models, distances, show_progress, advise):
    for k, job in enumerate(jobs):
        model = models[k] if models is not None else None
        distance = distances[k] if distances is not None else None
        total = view_grid(model, job.options.bake.grid).count * len(model.poses) if model is not None else None
        with tqdm(total=total, unit="cell", desc=os.path.basename(job.source), disable=not show_progress,
                  leave=False, file=sys.stderr) as bar:
            outcome = _attempt(job, model=model, progress=bar.update, outline_distance=distance, advise=advise)
        on_outcome(k, outcome)


def _worker_pool(workers):
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_start, initargs=(os.getpid(),))


def _export_in_workers(jobs, on_outcome, workers, show_progress, advise):
    """N spawned workers; outcomes in job order (deterministic logs). A worker that dies (the
    kernel's out-of-memory killer, a crash) breaks the whole pool: every job not yet done, on any
    worker, is lost with it, and which one killed its worker cannot be told. Each lost job is
    exported again, one at a time, in a worker of its own."""
    pools = [_worker_pool(min(workers, len(jobs)))]
    broken = False
    try:
        with tqdm(total=len(jobs), unit="model", disable=not show_progress, file=sys.stderr) as bar:
            # Submitted from this (the main) thread, which spawns the workers: their parent-death
            # signal is tied to this thread, which lives as long as the command.
            futures = []
            for job in jobs:
                try:
                    future = pools[0].submit(_export_one, job, advise)
                except BrokenProcessPool:  # a worker died already: the rest is exported alone below
                    future = None
                else:
                    future.add_done_callback(lambda f: _count_done(f, bar))
                futures.append(future)
            for k, future in enumerate(futures):
                try:
                    if future is None:
                        raise BrokenProcessPool("not submitted")
                    outcome = _result(future)
                except BrokenProcessPool:
                    broken = True
                    pools.append(_worker_pool(1))
                    try:
                        outcome = _result(pools[-1].submit(_export_one, jobs[k], advise))
                    except BrokenProcessPool:
                        outcome = ExportOutcome(False, reason="its worker process died")
                    pools[-1].shutdown()
                    bar.update(1)
                on_outcome(k, outcome)
    except BaseException:
        _stop_workers(pools)
        raise
    for pool in pools:
        pool.shutdown()
    # What dead workers were writing (they are reaped by now).
    return remove_stale_temporaries_of([job.output for job in jobs]) if broken else []


def _count_done(future, bar):
    """A done future's step of the progress bar; a job lost with a broken pool counts once it is exported again."""
    if future.cancelled() or not isinstance(future.exception(), BrokenProcessPool):
        bar.update(1)


def _result(future):
    """The future's result, waited for in short steps: a signal that another thread of this process
    took does not wake a wait on a lock, so this thread looks at the pending signals every step."""
    while True:
        try:
            return future.result(timeout=0.2)
        except FutureTimeout:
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


def _export_one(job, advise):
    """Worker: export one job; returns its `ExportOutcome`."""
    global _busy
    try:
        _busy = True
        return _attempt(job, advise=advise)
    except _Stop as e:
        os._exit(128 + e.args[0])  # the temporary file is removed by now
    finally:
        _busy = False
