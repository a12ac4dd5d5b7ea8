"""`toon25d view FILE`: the interactive viewer (a pyglet window).

FILE is a `.glb` from ``toon25d export``, a source model (``*.toon.json``) or an SVG drawing,
which is exported to a temporary file first (the player itself only ever reads
the `.glb`). Drag to turn, shift-drag to roll, 1-6 for the six named views,
K for the key views, L for limited / smooth, space to play poses, T for a
turntable, R to reset, S for a screenshot, H for the HUD; see docs/player.md.
With --watch it reloads FILE whenever the file is saved (a drawing is imported
again); a save that fails keeps the last good model on screen and shows the
error in the window.
"""
import contextlib
import os
import sys
import tempfile
import threading
import time

from toon25d.errors import UserError
from toon25d.inputs import is_source, read_source


def is_source_model(path):
    """Whether a path names a source model or a drawing (exported before playing) rather than a `.glb`."""
    return is_source(path)


@contextlib.contextmanager
def open_glb(path, quiet=False):
    """Yield the path of a `.glb` for FILE: FILE itself, or a temporary export of a source model or drawing."""
    if not os.path.exists(path):
        raise UserError(f"{path}: no such file")
    if not is_source(path):
        yield path
        return
    from toon25d.exporter import WriteError, export_model

    model = read_source(path)
    with tempfile.TemporaryDirectory(prefix="toon25d-view-") as folder:
        out = os.path.join(folder, os.path.basename(path).rsplit(".", 2)[0] + ".glb")
        if not quiet:
            print(f"exporting {path} ...", file=sys.stderr, flush=True)
        try:
            export_model(model, out)
        except WriteError as e:
            raise UserError(str(e)) from None
        yield out


@contextlib.contextmanager
def open_character(path, quiet=False):
    """Yield the loaded `Character` of FILE (a `.glb`, a source model or a drawing); errors become UserError."""
    from toon25d.runtime import LoadError, load_character

    with open_glb(path, quiet) as glb:
        try:
            character = load_character(glb)
        except LoadError as e:
            raise UserError(str(e)) from None
        yield character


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


def load_file(path):
    """The `Character` of FILE, all in memory: a `.glb` is loaded, a source model or a drawing is
    read (`toon25d.inputs.read_source`), exported to bytes and loaded from them.

    Raises
    ------
    UserError, toon25d.core.ModelError, toon25d.runtime.LoadError, or an exporter error.
    """
    from toon25d.runtime import load_bytes, load_character

    if not is_source(path):
        return load_character(path)
    from toon25d.exporter import export_bytes

    model = read_source(path)
    data, _ = export_bytes(model)
    return load_bytes(data)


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
        from toon25d.exporter import GlbFormatError, WriteError
        from toon25d.runtime import LoadError, RenderError

        try:
            return self.load(self.path)
        except ModelError as e:
            return _problems("\n".join(str(p) for p in e.problems) if getattr(e, "problems", None) else e, self.path)
        except (UserError, LoadError, GlbFormatError, WriteError, RenderError, OSError, ValueError) as e:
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


def add_parser(sub):
    from toon25d.cmd_render import add_common, parse_size, parse_view

    p = sub.add_parser("view", help="open a .glb (or a source model) in the interactive viewer",
                       description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("file", metavar="FILE", help="a .glb from toon25d export, a source model (*.toon.json) or an SVG drawing")
    p.add_argument("--view", type=parse_view, default=(0.0, 0.0, 0.0), metavar="Y,P,R",
                   help="starting yaw,pitch,roll in degrees (default 0,0,0)")
    add_common(p)
    p.add_argument("--size", type=parse_size, default=(800, 800), metavar="WxH", help="window size (default 800x800)")
    p.add_argument("--samples", type=int, default=4, metavar="N", help="multisampling where available (default 4)")
    p.add_argument("--max-fps", type=float, default=60.0, metavar="N",
                   help="redraw rate cap, 0 for as fast as possible (default 60)")
    p.add_argument("--screenshot-dir", default=".", metavar="DIR", help="where S saves PNGs (default .)")
    p.add_argument("--trace", metavar="FILE", help="append the view state as JSON lines (for tests and scripts)")
    p.add_argument("--frames", type=int, default=None, metavar="N", help="close after N frames")
    p.add_argument("--watch", action="store_true",
                   help="reload FILE whenever it is saved (a drawing or model is imported and exported again, in "
                        "memory); a failed save keeps the last good model and shows the error in the window")
    p.set_defaults(run=run)


def run(args):
    if not os.path.isdir(args.screenshot_dir):
        raise UserError(f"--screenshot-dir {args.screenshot_dir}: no such folder")
    watcher = None
    if args.watch:
        if not os.path.exists(args.file):
            raise UserError(f"{args.file}: no such file")
        watcher = SourceWatcher(args.file)
        if is_source(args.file):
            print(f"exporting {args.file} ...", file=sys.stderr, flush=True)
        opened = contextlib.nullcontext(watcher.load_now())
    else:
        opened = open_character(args.file)
    with opened as character:
        try:
            import pyglet  # noqa: F401
        except ImportError as e:
            raise UserError(f"the viewer needs pyglet ({e}); pip install 'toon25d[runtime]'") from None
        from toon25d.runtime import RenderError
        from toon25d.runtime.viewer_window import open_window

        try:
            open_window(character, size=args.size, start=args.view, mode=args.mode, time=args.time,
                        trace=args.trace, screenshot_dir=args.screenshot_dir, max_frames=args.frames,
                        max_fps=args.max_fps, samples=args.samples, reload=watcher)
        except RenderError as e:
            raise UserError(str(e)) from None
        except Exception as e:  # pyglet's display errors (no DISPLAY, no GLX) have no common base class
            if type(e).__module__.startswith("pyglet"):
                raise UserError(f"cannot open a window: {e} (set DISPLAY, or use toon25d render)") from None
            raise
    return 0
