"""A command's output file written through toon25d's one atomic writer
(`toon25d.runtime.atomic_files.write_atomic`: a temporary file in the same folder, then a
rename), its failure shown as a `UserError`."""
import os

from toon25d.cli.errors import UserError
from toon25d.runtime.atomic_files import WriteError, write_atomic


def check_output_folder(path):
    """Raise UserError unless the output's folder exists."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserError(f"cannot write {path}: no folder {folder}")


def write_bytes_atomically(path, data, name_the_file=False):
    """Write bytes atomically; errors become UserError (the writer's reason, after ``cannot write
    PATH: `` when `name_the_file`)."""
    try:
        write_atomic(path, data)
    except WriteError as e:
        raise UserError(f"cannot write {path}: {e.reason}" if name_the_file else e.reason) from None
