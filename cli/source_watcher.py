"""source_watcher: live reload of a file the user is editing (`view --watch`, `preview --serve`).

Polls the file's stat (no file-system events, no dependency); once a change has held still it
loads the file again in a background thread, so a window or a server keeps running meanwhile.
"""
import os
import sys
import threading
import time

from toon25d.errors import UserError
from toon25d.inputs import load_file


STABLE_SECONDS = 0.2  # a changed file is read once it has stayed the same this long


def _signature(path):
    """What a save changes: (mtime, size, inode), or None while the file is missing."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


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


class SourceWatcher:
    """Live reload for ``toon25d view FILE --watch``: the ``reload`` object of `open_window`.

    `poll` (called by the window four times a second) checks FILE's modification
    time, size and inode with `os.stat` (no file-system events, no dependency).
    Once a change has held still for `stable` seconds (editors write in several
    steps; Inkscape writes a temporary file and renames it), FILE is loaded
    again with `load` in a background thread, so the window keeps drawing while
    a model is exported; a later `poll` hands over the result. If FILE changed
    again while it was being loaded, the result is dropped and the new save is
    loaded instead. Every outcome is printed on `log`: ``reloaded FILE (N parts)``,
    or the error, one ``FILE: problem`` line per problem.

    Parameters
    ----------
    path : str
    load : callable, optional
        ``load(path) -> Character``, raising on a bad file (default `load_file`).
    stable : float
        Seconds a change must hold still before it is read.
    clock : callable
        Monotonic seconds (tests pass a fake one).
    background : bool
        Load in a thread (the window) or inside `poll` (tests).
    log : file, optional
        Where the outcome lines go (default stderr).
    """

    def __init__(self, path, load=None, stable=STABLE_SECONDS, clock=time.monotonic, background=True, log=None):
        self.path = os.fspath(path)
        self.name = os.path.basename(self.path)
        self.load = load or load_file
        self.stable = stable
        self.clock = clock
        self.background = background
        self.log = log
        self.loaded = self._seen = _signature(self.path)  # the save on screen; the last one seen
        self._seen_at = clock()
        self._job = None
        self.reloads = 0
        self.errors = 0

    def load_now(self):
        """Load FILE once, now (the first model of the window); errors raise `UserError`."""
        sig = _signature(self.path)
        result = self._attempt()
        if isinstance(result, list):
            raise UserError("\n".join(f"{self.path}: {p}" for p in result))
        self.loaded = self._seen = sig
        self._seen_at = self.clock()
        return result

    def _attempt(self):
        """The new character, or the error's lines."""
        from toon25d.core import ModelError
        from toon25d.exporter import WriteError
        from toon25d.runtime import LoadError, RenderError

        try:
            return self.load(self.path)
        except ModelError as e:
            return _problems("\n".join(str(p) for p in e.problems) if getattr(e, "problems", None) else e, self.path)
        except (UserError, LoadError, WriteError, RenderError, OSError, ValueError) as e:
            return _problems(e, self.path)
        except Exception as e:  # noqa: BLE001  a bug in an importer must not close the artist's window
            return [f"unexpected {type(e).__name__} while loading: {e}"]

    def poll(self):
        """None (nothing new), a new `Character`, or an error message (``NAME: problem`` lines)."""
        job = self._job
        if job is not None:
            if job.is_alive():
                return None
            self._job = None
            return self._finish(job.sig, job.result)
        sig = _signature(self.path)
        now = self.clock()
        if sig != self._seen:  # a change: wait for it to hold still
            self._seen, self._seen_at = sig, now
            return None
        if sig == self.loaded or now - self._seen_at < self.stable:
            return None
        if not self.background:
            return self._finish(sig, self._attempt())
        self._job = _Job(self._attempt, sig)
        self._job.start()
        return None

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

    def close(self):
        """Forget a load in progress (its thread is a daemon and ends on its own)."""
        self._job = None


class _Job(threading.Thread):
    def __init__(self, fn, sig):
        super().__init__(name="toon25d-reload", daemon=True)
        self.fn, self.sig, self.result = fn, sig, None

    def run(self):
        self.result = self.fn()
