"""Reading what a caller names: a source model or an SVG drawing, as a validated `Model`.

A ``*.toon.json`` source model is read and checked; an SVG drawing is imported in memory (nothing
is written next to it). Errors are `toon25d.errors.InputError` with every located problem, one
per line; an import's warnings and notes go to a log function (by default printed on stderr).
"""
import os
import sys
from typing import TYPE_CHECKING, Callable, Iterable

from toon25d.core import Model, ModelError, read_model
from toon25d.errors import InputError
from toon25d.file_names import is_drawing

if TYPE_CHECKING:  # the SVG stack loads only when a drawing is read (see read_source_and_distance)
    from toon25d.authoring import ImportOptions

# How the importer marks a warning that is only a note (`print_warnings`).
NOTE = "note: "


def _as_is(item: object) -> object:
    return item


def read_source(path: "str | os.PathLike", import_options: "ImportOptions | None" = None,
                advise: Callable = _as_is) -> Model:
    """The validated `Model` of a ``*.toon.json`` file or an SVG drawing.

    Parameters
    ----------
    path : str or os.PathLike
    import_options : toon25d.authoring.ImportOptions, optional
        For drawings only (depth mode, edge length, mirroring).
    advise : callable, optional
        How a drawing's problems and warnings are worded for the caller: each goes through it
        before it is shown (the command line words their hints in its flags by their codes;
        `toon25d.cli.advice.advised`). By default the library's own words.

    Returns
    -------
    model : toon25d.core.Model

    Raises
    ------
    InputError
        With every located problem, one per line.
    """
    return read_source_and_distance(path, import_options, advise)[0]


def read_source_and_distance(path: "str | os.PathLike", import_options: "ImportOptions | None" = None,
                             advise: Callable = _as_is) -> "tuple[Model, float | None]":
    """`read_source`, and for a drawing how far its meshes stray from the drawn outlines.

    Returns
    -------
    model : toon25d.core.Model
    outline_distance : float or None
        `ImportResult.outline_distance` (a fraction of the height) for a drawing, None for a source model.

    Raises
    ------
    InputError
        With every located problem, one per line; an import's warnings go to stderr first, each once.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if is_drawing(path):
        # The SVG stack (svgelements, lxml, shapely) loads only when a drawing is read: the command
        # line imports this module to build its parser.
        from toon25d.authoring import DrawingError, import_drawing  # noqa: PLC0415

        try:
            result = import_drawing(path, import_options)
        except DrawingError as e:
            print_warnings([advise(w) for w in e.warnings], f"toon25d: {path}: ")
            raise InputError("\n".join(str(advise(p)) for p in e.problems)) from None
        print_warnings([advise(w) for w in result.warnings], f"toon25d: {path}: ")
        return result.model, result.outline_distance
    try:
        return read_model(path), None
    except ModelError as e:
        raise InputError("\n".join(f"{path}: {p}" for p in e.problems)) from None


def print_warnings(warnings: Iterable[str], prefix: str) -> None:
    """Print an import's warnings to stderr, each once, then its notes.

    The importer gives a note (what it did on its own, nothing to fix: a view made mirrored, a
    stacking order kept as drawn) as a warning that starts with ``note: ``; it is printed as a
    note, after the warnings, which may need the artist. The importer says each thing once; the
    check here keeps a repeated line (the same text about the same element) from reaching the
    artist twice whatever step repeated it.

    Parameters
    ----------
    warnings : iterable of str
    prefix : str
        Put before ``warning: `` or ``note: `` on each line (``toon25d import: ``).
    """
    unique = list(dict.fromkeys(warnings))
    for warning in unique:
        if not warning.startswith(NOTE):
            print(f"{prefix}warning: {warning}", file=sys.stderr)
    for warning in unique:
        if warning.startswith(NOTE):
            print(f"{prefix}{warning}", file=sys.stderr)
