"""`toon25d.open`: any file a player plays, as a loaded `Character`, all in memory."""
import os
from typing import Callable, Optional

from toon25d.exporter import export_bytes
from toon25d.runtime import Character, load_bytes, load_character
from toon25d.file_names import is_source
from toon25d.source_files import read_source


def open_character(path: "str | os.PathLike", advise: Optional[Callable] = None) -> Character:
    """The `Character` of FILE: a `.glb` is loaded; a source model or a drawing is read
    (`toon25d.source_files.read_source`), baked to bytes and loaded from them, never through a
    temporary file.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.glb``, a ``*.toon.json`` source model or an SVG drawing.
    advise : callable, optional
        How a drawing's problems and warnings are worded (`toon25d.source_files.read_source`).

    Returns
    -------
    character : toon25d.runtime.Character

    Raises
    ------
    toon25d.errors.InputError
        A source that is missing or invalid, with every located problem.
    toon25d.runtime.LoadError
        A ``.glb`` that cannot be played.
    toon25d.exporter.WriteError
        A source whose bake fails (over a file-format limit).
    """
    if not is_source(path):
        return load_character(path)
    data, _ = export_bytes(read_source(path) if advise is None else read_source(path, advise=advise))
    return load_bytes(data)
