"""atomic_files: toon25d's one atomic writer: a file appears whole or not at all.

The files of every command (export, import, export-svg, edit, preview, render, sheet, paper,
godot-addon) and the viewer's screenshots go through `write_atomic`: the bytes go to a temporary
file in the target's own folder
(same filesystem, so the rename is atomic), are flushed and fsynced, and `os.replace` puts the file
in place. On any exception, KeyboardInterrupt included (and SIGTERM, which the command line turns
into an exception), the temporary file is removed and the target is left as it was: absent, or its
previous version. The bytes are the caller's, exactly.

The module lives in `toon25d.runtime` because the runtime may import nothing of `toon25d.core` or
`toon25d.exporter`, while both of those, and the command line, may import the runtime; every
layer writes its files through `write_atomic` (`toon25d.exporter` exports it with `WriteError`).

Temporary files
---------------
A temporary file is named ``.<target>.toon25d-<pid>-<12 hex digits>.tmp`` (`TEMP_NAME`), e.g.
``.mouse.glb.toon25d-4242-9f86d081884c.tmp``: hidden, next to its target, with the id of the
process writing it. The writer holds an exclusive ``flock`` on it from its creation to the rename,
and the kernel drops that lock when the writer dies, however it dies.

Only a hard kill (SIGKILL, a crash, a power cut) can leave one behind, never a partial target.
`remove_stale_temporaries(folder)` removes those, and nothing else: a file whose name matches
`TEMP_NAME` exactly, that is a plain file, that no one holds the lock of, and whose writer pid is
not a running process (or that has not been modified for a day, the pid being then someone else's).
Where a lock cannot be taken at all (no ``fcntl``, a filesystem without locks) it removes nothing.
"""
from __future__ import annotations

import os
import re
import signal
import stat
import time
from typing import TYPE_CHECKING, BinaryIO, Callable, Optional, Sequence, Union

try:
    import fcntl
except ImportError:  # Windows: writes stay atomic; stale temporary files are left alone
    fcntl = None

if TYPE_CHECKING:  # PIL is the caller's: the writer itself needs none
    from PIL import Image

_HELD_SIGNALS = {signal.SIGINT, signal.SIGTERM} if hasattr(signal, "pthread_sigmask") else None

TEMP_NAME = re.compile(r"\.(?P<target>.+)\.toon25d-(?P<pid>[1-9][0-9]{0,9})-(?P<tag>[0-9a-f]{12})\.tmp", re.DOTALL)
"""The exact name of a temporary file of `write_atomic` (match with ``fullmatch``)."""

STALE_AFTER = 86400.0
"""Seconds without a change after which an unlocked temporary file is stale even if its pid runs."""


class WriteError(OSError):
    """An output that cannot be written; the message names the operation, the path and the reason.

    Attributes
    ----------
    operation : str or None
        What failed (``"write_atomic"``, ``"export"``): the message's prefix, if any.
    reason : str
        The message without the prefix, for a command that names the operation itself.
    """

    def __init__(self, reason: str, operation: Optional[str] = None) -> None:
        super().__init__(reason if operation is None else f"{operation}: {reason}")
        self.operation, self.reason = operation, reason

    def __str__(self):
        return self.reason if self.operation is None else f"{self.operation}: {self.reason}"


def write_atomic(path: Union[str, os.PathLike], data: Union[bytes, bytearray, memoryview, Callable[[BinaryIO], object]],
                 chunk: int = 1 << 20, progress: Optional[Callable[[int], object]] = None) -> None:
    """Write `data` to `path` atomically.

    Parameters
    ----------
    path : str or os.PathLike
    data : bytes-like, or callable
        The file's bytes, or ``data(file_object)``, which writes them (e.g. a PIL image's ``save``).
    chunk : int
        Bytes per write call (bytes only).
    progress : callable, optional
        Called with the number of bytes written so far after every chunk (bytes only).

    Raises
    ------
    WriteError
        When the folder is missing or not writable, `path` is a folder, or the write fails
        (nothing is left behind). Other exceptions of a `data` callable go through unchanged,
        after the temporary file is removed.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise WriteError(f"output folder {folder} does not exist", operation="write_atomic")
    if os.path.isdir(path):
        raise WriteError(f"{path} is a folder, not a file name", operation="write_atomic")
    # SIGINT and SIGTERM wait while the temporary file is created, so that one cannot land between
    # its creation and the `try` that removes it; they land right after, inside it.
    held = _hold_signals()
    try:
        fd, tmp = _create_temporary(folder, os.path.basename(path))
    except OSError as e:
        _release_signals(held)
        raise WriteError(f"cannot write in {folder}: {e.strerror or e}", operation="write_atomic") from None
    f = None
    try:
        _release_signals(held)
        f = os.fdopen(fd, "wb")
        if callable(data):
            data(f)
        else:
            view = memoryview(data)
            for start in range(0, len(view), chunk):
                f.write(view[start:start + chunk])
                if progress is not None:
                    progress(min(start + chunk, len(view)))
        f.flush()
        os.fsync(f.fileno())
        if fcntl is None:
            f.close()  # Windows renames no open file (and there is no lock to keep)
        os.replace(tmp, path)
    except BaseException as e:
        held = _hold_signals()  # a second Ctrl-C must not stop the cleanup halfway
        try:
            _close(f, fd)
            try:
                os.unlink(tmp)
            except OSError:
                pass
        finally:
            _release_signals(held)
        if isinstance(e, OSError) and not isinstance(e, WriteError):
            raise WriteError(f"cannot write {path}: {e.strerror or e}", operation="write_atomic") from None
        raise
    _close(f, fd)  # after the rename: the lock is held until the target is in place


def _close(f, fd):
    """Close the temporary file whatever state its writing stopped in."""
    try:
        if f is None:
            os.close(fd)
        else:
            f.close()  # may retry a failed flush, and fail again: the file is being dropped anyway
    except OSError:
        pass


def _create_temporary(folder, name):
    """A new, locked temporary file for `name` in `folder`: (fd, path)."""
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL
    for extra in ("O_NOFOLLOW", "O_CLOEXEC", "O_BINARY"):
        flags |= getattr(os, extra, 0)
    for _ in range(100):
        tmp = os.path.join(folder, f".{name}.toon25d-{os.getpid()}-{os.urandom(6).hex()}.tmp")
        try:
            fd = os.open(tmp, flags, 0o666)  # the umask applies, as for a plain open()
        except FileExistsError:
            continue
        if fcntl is None:
            return fd, tmp
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            return fd, tmp  # no locks on this filesystem: then no one removes it either
        if os.fstat(fd).st_nlink:
            return fd, tmp
        # A cleaner took it for stale between its creation and the lock (a writer it cannot see):
        # it is gone from the folder, so take another name.
        os.close(fd)
    raise FileExistsError(f"no free temporary name for {name}")


def _hold_signals():
    if _HELD_SIGNALS is None:
        return None
    try:
        return signal.pthread_sigmask(signal.SIG_BLOCK, _HELD_SIGNALS)
    except (OSError, ValueError):
        return None


def _release_signals(previous):
    if previous is not None:
        # Pending signals are delivered here, and their Python handlers run before this returns.
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def remove_stale_temporaries(folder: Union[str, os.PathLike]) -> list[str]:
    """Remove the temporary files that hard-killed writes left in `folder` (see the module's
    docstring for exactly which); returns their paths, sorted. Never raises for a file."""
    if fcntl is None:
        return []
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return []
    for entry in entries:
        m = TEMP_NAME.fullmatch(entry.name)
        if m is None:
            continue
        try:
            if _remove_if_stale(entry.path, int(m["pid"])):
                removed.append(entry.path)
        except OSError:
            continue
    return sorted(removed)


def _remove_if_stale(path, pid):
    st = os.lstat(path)
    if not stat.S_ISREG(st.st_mode):
        return False
    if _running(pid) and time.time() - st.st_mtime < STALE_AFTER:
        return False
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
                 | getattr(os, "O_NONBLOCK", 0))
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False  # its writer is at work (or locks are not supported here)
        held = os.fstat(fd)
        now = os.lstat(path)
        if not held.st_nlink or (now.st_dev, now.st_ino) != (held.st_dev, held.st_ino):
            return False  # renamed into place or removed meanwhile
        os.unlink(path)
        return True
    finally:
        os.close(fd)


def _running(pid):
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # e.g. another user's process
    return True


def save_png(image: Image.Image, path: Union[str, os.PathLike]) -> None:
    """One PIL image as a PNG, atomically."""
    write_atomic(path, lambda f: image.save(f, format="PNG"))


def save_gif(images: Sequence[Image.Image], path: Union[str, os.PathLike], fps: float = 24.0) -> None:
    """PIL images as a looping animated GIF (Pillow's adaptive palette per frame), atomically."""
    frames = [im.convert("RGB") for im in images]
    duration = max(20, int(round(1000.0 / fps)))
    write_atomic(path, lambda f: frames[0].save(f, format="GIF", save_all=True, append_images=frames[1:],
                                                duration=duration, loop=0, optimize=True, disposal=1))


def save_png_sequence(images: Sequence[Image.Image], pattern: str) -> list[str]:
    """PIL images as numbered PNGs: `pattern` has one ``%d``-style field (``turn_%03d.png``).

    Returns
    -------
    paths : list of str
    """
    paths = [pattern % k for k in range(len(images))]
    for image, path in zip(images, paths):
        save_png(image, path)
    return paths
