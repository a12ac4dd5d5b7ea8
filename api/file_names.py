"""What a file is by its name: a drawing, a source model or a `.glb`, and the name of a model's outputs."""
import os

# Longest first: ``parade.toon.json`` is ``parade``, not ``parade.toon``.
SUFFIXES = (".toon.json", ".json", ".svg", ".glb", ".html", ".htm")


def is_drawing(path: "str | os.PathLike") -> bool:
    """Whether a path names an SVG drawing (imported before use)."""
    return os.fspath(path).lower().endswith(".svg")


def is_source(path: "str | os.PathLike") -> bool:
    """Whether a path names a source model or a drawing, rather than a `.glb`."""
    p = os.fspath(path).lower()
    return p.endswith(".json") or p.endswith(".svg")


def model_stem(path: "str | os.PathLike") -> str:
    """``parade`` of ``parade.toon.json``, ``parade.svg``, ``parade.glb`` or ``parade.html`` (any
    letter case): the name an export, a preview or a watcher gives what it writes. A name that is
    only a suffix (``.svg``) is its own stem."""
    name = os.path.basename(os.fspath(path))
    for suffix in SUFFIXES:
        if name.lower().endswith(suffix):
            return name[:-len(suffix)] or name
    return name
