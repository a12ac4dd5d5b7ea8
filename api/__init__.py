"""toon25d: view-dependent 2.5D cartoon characters, baked into glTF for games.

The package root is the library's public face; the layers are subpackages:

- `toon25d.file_format`: the rules of the file, shared by writer and readers (angles, named
  views, grid axes, the pose timeline, sRGB, the part table). Imports nothing of toon25d.
- `toon25d.core`: the method (source models, weights, anchors, ARAP blending, the solver).
- `toon25d.authoring`: SVG drawings in and out, meshing, the editor.
- `toon25d.exporter`: the view grid baked into glTF.
- `toon25d.runtime`: the players; reads only the file, never the solver.
- `toon25d.reports`: contact sheets and the paper's comparisons.
- `toon25d.cli`: the command line, one client of the above.

Names here load their layer on first use, so ``import toon25d.runtime`` stays solver-free.
"""
import importlib

__version__ = "0.1.0"

# Public names and the modules that hold them, imported on first use (PEP 562).
_LAZY = {
    "open": ("toon25d.open_character", "open_character"),
    "read_source": ("toon25d.source_files", "read_source"),
    "InputError": ("toon25d.errors", "InputError"),
    "ExportJob": ("toon25d.batch_export", "ExportJob"),
    "export_batch": ("toon25d.batch_export", "export_batch"),
}


def __getattr__(name):
    if name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module), attribute)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'toon25d' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
