"""source_watcher: live reload of a file the user is editing (`view --watch`, `preview --serve`).

Polls the file's stat (no file-system events, no dependency); once a change has held still it
loads the file again in a loader process, so a window or a server keeps running meanwhile, and a
load that never ends (an import that runs away, a file swapped for a FIFO while it was opened) is
stopped: the next save is always read.
"""
import multiprocessing
import os
import pickle
import signal
import stat
import sys
import threading
import time
from typing import Callable, Optional, TextIO

from toon25d.core import ModelError
from toon25d.core.json_file import file_kind
from toon25d.exporter import WriteError
from toon25d.runtime import LoadError, RenderError
from toon25d.errors import InputError
from toon25d.open_character import open_character


STABLE_SECONDS = 0.2  # a changed file is read once it has stayed the same this long
LOAD_SECONDS = 120.0  # a reload still running after this is stopped and reported (bigger bakes are for `toon25d export`)
MAX_WATCHED_BYTES = 512 * 2**20  # a larger file is refused unread: the runtime's limit for a whole .glb (glb_container)


def _signature(path):
    """What a save changes: (mtime, size, inode), or None while the file is missing."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


def file_problem(path: str) -> Optional[str]:
    """Why FILE is not loaded, seen from its stat alone (nothing is opened), or None.

    A FIFO would block the load's open, a device such as /dev/zero never ends, and a file over
    `MAX_WATCHED_BYTES` (a 3 GB sparse file costs no disk) would be read whole into memory.
    """
    try:
        st = os.stat(path)  # through a symbolic link: a link to /dev/zero is a device
    except FileNotFoundError:
        return "no such file"
    except OSError as e:
        return f"cannot read the file: {e.strerror or e}"
    if not stat.S_ISREG(st.st_mode):
        return f"is {file_kind(st.st_mode)}, not a regular file"
    if st.st_size > MAX_WATCHED_BYTES:
        return f"is {st.st_size} bytes, over the {MAX_WATCHED_BYTES}-byte limit of a watched file"
    return None


def _problems(message, path):
    """The lines of an error message, without a leading ``PATH: `` (it is added back when shown)."""
    prefixes = {f"{p}: " for p in (path, os.path.abspath(path), os.path.basename(path))}
    out = []
    for line in str(message).splitlines() or [""]:
        for prefix in prefixes:
            if line.startswith(prefix):
                line = line[len(prefix):]
                break
        if line.strip():
            out.append(line)
    return out or ["unreadable (no message)"]


def _load_lines(load, path):
    """``load(path)``: the new character, or the error's lines."""
    try:
        return load(path)
    except ModelError as e:
        return _problems("\n".join(str(p) for p in e.problems) if getattr(e, "problems", None) else e, path)
    except (InputError, LoadError, WriteError, RenderError, OSError, ValueError) as e:
        return _problems(e, path)
    except MemoryError:
        return ["out of memory while loading"]
    except Exception as e:  # noqa: BLE001  a bug in an importer must not close the artist's window
        return [f"unexpected {type(e).__name__} while loading: {e}"]


class SourceWatcher:
    """Live reload for ``toon25d view FILE --watch``: the ``reload`` object of `open_window`.

    `poll` (called by the window four times a second) checks FILE's modification
    time, size and inode with `os.stat` (no file-system events, no dependency).
    Once a change has held still for `stable` seconds (editors write in several
    steps; Inkscape writes a temporary file and renames it), FILE is checked
    (`file_problem`: a FIFO, a device or a file over `MAX_WATCHED_BYTES` is an
    error, never opened) and loaded again with `load` in a loader process, so the
    window keeps drawing while a model is exported; a later `poll` hands over the
    result. If FILE changes again while it is being loaded, or the load runs past
    `deadline`, the loader process is killed (a new one takes its place) and the
    new save is loaded instead, or the overrun is reported: a load that never ends
    never stops the next save from showing. Every outcome is printed on `log`:
    ``reloaded FILE (N parts)``, or the error, one ``FILE: problem`` line per problem.

    Parameters
    ----------
    path : str
    load : callable, optional
        ``load(path) -> Character``, raising on a bad file (default `toon25d.open`). Run in the
        loader process, so it must pickle (a module-level function); one that does not is run
        on a thread instead, and a load that overruns is abandoned there (its result dropped).
    stable : float
        Seconds a change must hold still before it is read.
    clock : callable
        Monotonic seconds (tests pass a fake one).
    background : bool
        Load in a loader process (the window, the server) or inside `poll` (tests).
    log : file, optional
        Where the outcome lines go (default stderr).
    deadline : float
        Seconds a background load may run before it is stopped and reported.
    """

    def __init__(self, path: "str | os.PathLike", load: Optional[Callable] = None, stable: float = STABLE_SECONDS,
                 clock: Callable[[], float] = time.monotonic, background: bool = True, log: Optional[TextIO] = None,
                 deadline: float = LOAD_SECONDS):
        self.path = os.fspath(path)
        self.name = os.path.basename(self.path)
        self.load = load or open_character
        self.stable = stable
        self.clock = clock
        self.background = background
        self.log = log
        self.deadline = deadline
        self.loaded = self._seen = _signature(self.path)  # the save on screen; the last one seen
        self._seen_at = clock()
        self._job = None
        self._loader = None
        self.reloads = 0
        self.errors = 0

    def load_now(self) -> object:
        """Load FILE once, now (the first model of the window); errors raise `InputError`."""
        sig = _signature(self.path)
        problem = file_problem(self.path)
        result = [problem] if problem is not None else self._attempt()
        if isinstance(result, list):
            raise InputError("\n".join(f"{self.path}: {p}" for p in result))
        self.loaded = self._seen = sig
        self._seen_at = self.clock()
        if self.background:
            self._loader_ready()  # started now, so it has imported what it needs by the first save
        return result

    def _attempt(self):
        """The new character, or the error's lines."""
        return _load_lines(self.load, self.path)

    def poll(self) -> object:
        """None (nothing new), a new `Character`, or an error message (``NAME: problem`` lines)."""
        job = self._job
        if job is not None:
            return self._poll_job(job)
        sig = _signature(self.path)
        now = self.clock()
        if sig != self._seen:  # a change: wait for it to hold still
            self._seen, self._seen_at = sig, now
            return None
        if sig == self.loaded or now - self._seen_at < self.stable:
            return None
        problem = file_problem(self.path)
        if problem is not None:
            return self._finish(sig, [problem])
        if not self.background:
            return self._finish(sig, self._attempt())
        self._job = self._start_job(sig, now)
        return None

    def _poll_job(self, job):
        if job.done(self.clock()):
            self._job = None
            return self._finish(job.sig, job.result())
        sig = _signature(self.path)
        now = self.clock()
        if sig != job.sig:  # saved again while loading: stop this load, read the new save once it holds still
            self._stop_job()
            self._seen, self._seen_at = sig, now
            return None
        if now - job.started >= self.deadline:
            self._stop_job()
            return self._finish(job.sig, [f"still loading after {self.deadline:g} s, stopped "
                                          f"(toon25d export shows where it spends its time)"])
        return None

    def _start_job(self, sig, now):
        loader = self._loader_ready()
        if loader is None:
            return _ThreadJob(self.load, self.path, sig, now)
        return _ProcessJob(loader, self.path, sig, now)

    def _loader_ready(self):
        """The loader process (started if need be), or None when `load` does not pickle."""
        if self._loader is not None and (self._loader.load is not self.load or not self._loader.alive()):
            self._loader.kill()  # `load` was replaced, or the process died
            self._loader = None
        if self._loader is None:
            try:
                self._loader = _Loader(self.load)
            except (pickle.PicklingError, TypeError, AttributeError):
                return None
        return self._loader

    def _stop_job(self):
        job, self._job = self._job, None
        if isinstance(job, _ProcessJob) and self._loader is job.loader:
            self._loader.kill()
            self._loader = None
            self._loader_ready()  # a fresh one, importing while the next save holds still

    def _finish(self, sig, result):
        now_sig = _signature(self.path)
        if now_sig != sig:  # saved again while loading: drop this one, read the new save once it holds still
            self._seen, self._seen_at = now_sig, self.clock()
            return None
        self.loaded = sig
        log = self.log or sys.stderr
        if isinstance(result, list):
            self.errors += 1
            for line in result:
                print(f"{self.path}: {line}", file=log, flush=True)
            return "\n".join(f"{self.name}: {line}" for line in result)
        self.reloads += 1
        print(f"reloaded {self.path} ({result.part_count} parts)", file=log, flush=True)
        return result

    def close(self) -> None:
        """Stop a load in progress and the loader process (a thread's load is abandoned: it is a
        daemon and ends on its own)."""
        self._job = None
        if self._loader is not None:
            self._loader.kill()
            self._loader = None


# ---- where loads run ---------------------------------------------------------------------------

_STARTED = "toon25d-loader: started"  # sent when a load begins: a new loader first imports its modules


def _loader_main(conn):
    """The loader process: ``(path, pickled load)`` in, `_STARTED` then `_load_lines` out, one at a
    time, until the pipe closes.

    A path of None only imports `load`'s module (the warm-up, while no save is waiting).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl+C is the parent's; it stops this process
    while True:
        try:
            path, pickled = conn.recv()
        except (EOFError, OSError):
            return  # the parent is gone
        try:
            load = pickle.loads(pickled)
        except Exception as e:  # noqa: BLE001  `load`'s module does not import here: say so, keep serving
            load = f"cannot load in the loader process: {type(e).__name__}: {e}"
        if path is None:
            continue
        try:
            conn.send(_STARTED)
            result = [load] if isinstance(load, str) else _load_lines(load, path)
            try:
                conn.send(result)
            except (pickle.PicklingError, TypeError, AttributeError) as e:
                conn.send([f"the loaded model cannot be handed over: {e}"])
        except OSError:
            return  # the parent closed the pipe


class _Loader:
    """A loader process for one `load` (spawned: it shares no lock or thread with the window or
    the server)."""

    def __init__(self, load):
        self.load, self.pickled = load, pickle.dumps(load)
        context = multiprocessing.get_context("spawn")
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_loader_main, args=(child,), name="toon25d-reload", daemon=True)
        self.process.start()
        child.close()
        self.conn.send((None, self.pickled))

    def send(self, path):
        self.conn.send((path, self.pickled))

    def alive(self):
        return self.process.is_alive()

    def kill(self):
        self.process.kill()
        self.process.join(timeout=5)
        self.conn.close()


class _ProcessJob:
    """One load in the loader process. Its deadline counts from when the load began there (a
    loader started for it imports its modules first) or, until then, from when it was sent."""

    def __init__(self, loader, path, sig, started):
        self.loader, self.sig, self.started = loader, sig, started
        self.value = self._pending = object()
        loader.send(path)

    def done(self, now):
        conn = self.loader.conn
        try:
            while self.value is self._pending and conn.poll():
                message = conn.recv()
                if isinstance(message, str) and message == _STARTED:
                    self.started = now
                else:
                    self.value = message
        except (EOFError, OSError):
            self._ended()
        if self.value is self._pending and not self.loader.alive() and not conn.poll():
            self._ended()
        return self.value is not self._pending

    def _ended(self):
        self.value = [f"the loader process ended while loading (exit status {self.loader.process.exitcode})"]

    def result(self):
        return self.value


class _ThreadJob(threading.Thread):
    """One load on a thread, for a `load` that does not pickle; abandoned (never joined) when stopped."""

    def __init__(self, fn, path, sig, started):
        super().__init__(name="toon25d-reload", daemon=True)
        self.fn, self.path, self.sig, self.started, self.value = fn, path, sig, started, None
        self.start()

    def done(self, now):
        return not self.is_alive()

    def result(self):
        return self.value

    def run(self):
        self.value = _load_lines(self.fn, self.path)
