"""Opening what the user names on the command line: a source model or a drawing.

Every command that takes a model (`export`, `view`, `render`, `sheet`, `solve`,
`bench`) accepts a ``*.toon.json`` source model or an SVG drawing; a drawing is
imported in memory (nothing is written next to it). Errors become `UserError`
with every located problem, one per line.
"""
import os
import sys

from toon25d.core import ModelError, read_model
from toon25d.errors import UserError


def is_drawing(path):
    """Whether a path names an SVG drawing (imported before use)."""
    return os.fspath(path).lower().endswith(".svg")


def is_source(path):
    """Whether a path names a source model or a drawing, rather than a `.glb`."""
    p = os.fspath(path).lower()
    return p.endswith(".json") or p.endswith(".svg")


def read_source(path, import_options=None):
    """The validated `Model` of a ``*.toon.json`` file or an SVG drawing.

    Parameters
    ----------
    path : str or os.PathLike
    import_options : toon25d.authoring.ImportOptions, optional
        For drawings only (depth mode, edge length, mirroring).

    Returns
    -------
    model : toon25d.core.Model

    Raises
    ------
    UserError
        With every located problem, one per line.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise UserError(f"{path}: no such file")
    if is_drawing(path):
        from toon25d.authoring import DrawingError, import_drawing

        try:
            result = import_drawing(path, import_options)
        except DrawingError as e:
            raise UserError(str(e)) from None
        for warning in result.warnings:
            print(f"toon25d: {path}: warning: {warning}", file=sys.stderr)
        return result.model
    try:
        return read_model(path)
    except ModelError as e:
        raise UserError("\n".join(f"{path}: {p}" for p in e.problems)) from None
