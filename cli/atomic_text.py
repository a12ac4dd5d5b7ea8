"""Writing a command's output file atomically, through toon25d's one atomic writer
(`toon25d.runtime.atomic_files`: a temporary file in the same folder, then a rename)."""
import os

from toon25d.cli.errors import UserError


def check_output_folder(path):
    """Raise UserError unless the output's folder exists."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserError(f"cannot write {path}: no folder {folder}")


def write_bytes_atomically(path, data):
    """Write bytes atomically; errors become UserError (without the writer's operation name)."""
    from toon25d.runtime.atomic_files import WriteError, write_atomic

    try:
        write_atomic(path, data)
    except WriteError as e:
        raise UserError(e.reason) from None
