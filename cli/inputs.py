"""Opening what the user names on the command line, for the players' commands.

The library reads and opens files (`toon25d.source_files`, `toon25d.open`); a command adds a line
on stderr while a source is baked in memory, and shows every failure as a `UserError`.
"""
import os
import sys

from toon25d.cli.advice import advised
from toon25d.cli.errors import UserError
from toon25d.errors import InputError
from toon25d.exporter import WriteError
from toon25d.open_character import open_character
from toon25d.runtime import LoadError
from toon25d.file_names import is_source


def open_named_file(path, quiet=False):
    """The loaded `Character` of FILE (a `.glb`, a source model or a drawing); errors become
    `UserError`. A source is baked in memory (a line on stderr says so unless `quiet`)."""
    if not os.path.exists(path):
        raise UserError(f"{path}: no such file")
    if is_source(path) and not quiet:
        print(f"exporting {path} ...", file=sys.stderr, flush=True)
    try:
        return open_character(path, advise=advised)
    except WriteError as e:  # a bake over a limit: its advice in terms of export's flags
        reason = advised(e.reason)
        raise UserError(reason if e.operation is None else f"{e.operation}: {reason}") from None
    except (InputError, LoadError) as e:
        raise UserError(str(e)) from None
