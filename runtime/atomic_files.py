"""atomic_files: images written whole or not at all (a temporary file, then os.replace)."""
import os
import tempfile


class WriteError(OSError):
    """An output that cannot be written; the message names the path."""


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path, write):
    """Call ``write(file_object)`` on a temporary file next to `path`, then rename it to `path`.

    Raises
    ------
    WriteError
        The folder is missing or not writable, or writing failed (nothing is
        left behind).
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise WriteError(f"{path}: folder {folder} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1], dir=folder)
    except OSError as e:
        raise WriteError(f"{path}: cannot write in {folder} ({e.strerror or e})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, path)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(e, OSError):
            raise WriteError(f"{path}: {e.strerror or e}") from None
        raise


def save_png(image, path):
    """One PIL image as a PNG, atomically."""
    write_atomic(path, lambda f: image.save(f, format="PNG"))


def save_gif(images, path, fps=24.0):
    """PIL images as a looping animated GIF (Pillow's adaptive palette per frame), atomically."""
    frames = [im.convert("RGB") for im in images]
    duration = max(20, int(round(1000.0 / fps)))
    write_atomic(path, lambda f: frames[0].save(f, format="GIF", save_all=True, append_images=frames[1:],
                                                duration=duration, loop=0, optimize=True, disposal=1))


def save_png_sequence(images, pattern):
    """PIL images as numbered PNGs: `pattern` has one ``%d``-style field (``turn_%03d.png``).

    Returns
    -------
    paths : list of str
    """
    paths = [pattern % k for k in range(len(images))]
    for image, path in zip(images, paths):
        save_png(image, path)
    return paths
