"""Writing a command's output file atomically (a temporary file in the same folder, then a rename)."""
import os

from toon25d.errors import UserError


def check_output_folder(path):
    """Raise UserError unless the output's folder exists."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserError(f"cannot write {path}: no folder {folder}")


def write_bytes_atomically(path, data):
    """Write bytes through the exporter's atomic writer; errors become UserError."""
    from toon25d.exporter import WriteError
    from toon25d.exporter.atomic_write import write_atomic

    try:
        write_atomic(path, data)
    except WriteError as e:
        raise UserError(str(e).replace("write_atomic: ", "")) from None
