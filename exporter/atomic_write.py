"""atomic_write: a file appears whole or not at all (DESIGN 7).

The bytes go to a temporary file in the target's own folder (same filesystem, so
the rename is atomic), are flushed and fsynced, and `os.replace` puts the file in
place. On any exception, KeyboardInterrupt included, the temporary file is
removed and the target is left as it was (absent, or its previous version).
A hard kill (SIGKILL, power loss) can leave a ``.<name>.*.tmp`` file behind, never
a partial target.
"""
import os
import tempfile


class WriteError(OSError):
    """The output cannot be written; the message names the path and the reason."""


def write_atomic(path, data, chunk=1 << 20, progress=None):
    """Write `data` to `path` atomically.

    Parameters
    ----------
    path : str or os.PathLike
    data : bytes
    chunk : int
        Bytes per write call.
    progress : callable, optional
        Called with the number of bytes written so far after every chunk.

    Raises
    ------
    WriteError
        When the folder is missing or not writable, or the write fails.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise WriteError(f"write_atomic: output folder {folder} does not exist")
    if os.path.isdir(path):
        raise WriteError(f"write_atomic: {path} is a folder, not a file name")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
    except OSError as e:
        raise WriteError(f"write_atomic: cannot write in {folder}: {e.strerror or e}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            view = memoryview(data)
            for start in range(0, len(view), chunk):
                f.write(view[start:start + chunk])
                if progress is not None:
                    progress(min(start + chunk, len(view)))
            f.flush()
            os.fsync(f.fileno())
        # mkstemp makes the file 0600; give it the permissions a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(e, OSError) and not isinstance(e, WriteError):
            raise WriteError(f"write_atomic: cannot write {path}: {e.strerror or e}") from None
        raise
