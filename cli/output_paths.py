"""Output paths that must not name an input: the one check of every command that reads files and writes others.

`toon25d sheet X.svg -o X.svg` would replace the artist's drawing by a PNG, `export-svg X.svg
-o X.svg` would drop what the import does not keep (its notes layer, say). An output is refused
when it is one of the command's inputs: the same path, the same file through another path or a
symbolic link (``os.path.realpath``), or the same file under another name (a hard link: the same
device and inode, ``os.path.samefile``). The atomic writer would replace a link rather than write
through it, but a link that names the input is a slip all the same, and the input's other name
would no longer be what the user thinks it is.
"""
import os
import sys

from toon25d.cli.errors import UserError


def same_file(a, b):
    """Whether paths `a` and `b` name the same file (by path, through links, or as hard links of one file).

    Parameters
    ----------
    a, b : str or os.PathLike

    Returns
    -------
    bool
        False when either cannot be looked at (a missing output is compared by its resolved path).
    """
    try:
        if os.path.samefile(a, b):  # (st_dev, st_ino): hard links, symbolic links, other paths
            return True
    except (OSError, ValueError):
        pass  # one of them does not exist (yet): compare where the paths lead
    try:
        return os.path.realpath(a) == os.path.realpath(b)
    except (OSError, ValueError):
        return False


def check_not_inputs(outputs, inputs, option="-o"):
    """Refuse (UserError, exit status 1) an output that is one of the inputs, before any work is done.

    Parameters
    ----------
    outputs : iterable of str
        The files the command would write.
    inputs : iterable of str
        The files it reads; one that does not exist is left to the reader's own error.
    option : str
        How the command line names the outputs (``-o``, ``--turntable``, ``--report``), for the message.

    Raises
    ------
    UserError
        ``INPUT: OPTION OUTPUT is this input file (...): writing it would destroy the input; give another
        output path``.
    """
    inputs = [os.fspath(i) for i in inputs if os.path.exists(i)]
    for output in outputs:
        output = os.fspath(output)
        for source in inputs:
            if same_file(output, source):
                raise UserError(f"{source}: {option} {output} is this input file{_how(output, source)}: "
                                f"writing it would destroy the input; give another output path")


def _how(output, source):
    """What makes two paths one file, said in the message (nothing when they are the same text)."""
    if output == source:
        return ""
    if os.path.islink(output) or os.path.islink(source):
        return " (through a symbolic link)"
    if os.path.realpath(output) == os.path.realpath(source):
        return " (by another path)"
    return " (a hard link to it)"


def make_output_folder(path, command):
    """Create the folder that output `path` goes in, with its missing parents, and say so on stderr.

    `preview -o site/page.html` makes ``site/``: a page and the files beside it are a folder's
    worth, and a new folder for them is what the user asks for. Call it once the input has been
    read, so that a refused input leaves no empty folder behind.

    Parameters
    ----------
    path : str or os.PathLike
        The output file.
    command : str
        The command's name, for the line (``preview``).

    Returns
    -------
    folder : str or None
        The folder made (absolute), or None when it was there already.

    Raises
    ------
    UserError
        A file stands where a folder is needed, or the folder cannot be made (permissions).
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(folder):
        return None
    above = folder
    while not os.path.exists(above):
        above = os.path.dirname(above)
    if not os.path.isdir(above):
        raise UserError(f"cannot write {path}: {above} is a file, not a folder (give another output path)")
    try:
        os.makedirs(folder)
    except OSError as e:
        raise UserError(f"cannot write {path}: cannot make the folder {folder}: {e.strerror or e}") from None
    print(f"toon25d {command}: made the folder {folder} for {os.path.basename(path)}", file=sys.stderr)
    return folder
