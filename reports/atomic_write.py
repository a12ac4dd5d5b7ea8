"""Files of the paper report (figures, the Markdown) written whole or not at all: a temporary file, then a rename."""
import os
import tempfile
from pathlib import Path


def write_atomically(path, data):
    """Write bytes through a temporary file in the same folder, then rename; on any error nothing is left behind."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise
