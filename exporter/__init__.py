"""toon25d.exporter: a model's baked view grid as one glTF 2.0 `.glb` (the view grid and its glTF layout: docs/file-format.md).

One module per idea, each operation with an options dataclass of full defaults:

- `view_grid`   the grid of view rotations (`GridOptions`)
- `grid_refine` extra grid nodes where smooth mode needs them (`RefineOptions`)
- `turns`       each part's rigid turn per cell, and its shapes with it taken out
- `morph_basis` key-view targets, PCA correctives, cell weights (`MorphBasisOptions`)
- `layering`    depth -> node z (`LayeringOptions`)
- `bake_limits` what a bake would need, checked before it allocates (`BakeLimitError`)
- `bake`        every cell solved, the file's values and fidelity (`BakeOptions`)
- `fidelity`    how far the file's values are from the exact solver, over every cell
- `blend_cells` smooth mode's blend of the cells around a view (the refinement's and the check's)
- `between_cells` how far smooth mode is from the exact solver between the cells
- `write_glb`   the glTF layout (`GlbOptions`); `grid_extension` its root extension,
  `gltf_buffer` its binary buffer
- `export`      read + bake + write atomically (`ExportOptions`, `export_model`)
- `gltf_validator` the Khronos glTF-Validator through Node
"""
from toon25d.runtime.atomic_files import WriteError, write_atomic
from .bake import Bake, BakeOptions, bake
from .export import ExportOptions, ExportReport, export_bytes, export_model
from .gltf_validator import ValidatorUnavailable, validate_glb
from .grid_extension import NAME as EXTENSION_NAME
from .layering import LayeringOptions
from .morph_basis import MorphBasisOptions
from .view_grid import GridOptions, ViewGrid, view_grid
from .write_glb import GlbOptions, build_gltf, glb_bytes

__all__ = [
    "Bake", "BakeOptions", "bake",
    "ExportOptions", "ExportReport", "export_bytes", "export_model",
    "EXTENSION_NAME",
    "GlbOptions", "build_gltf", "glb_bytes",
    "GridOptions", "ViewGrid", "view_grid",
    "LayeringOptions",
    "MorphBasisOptions",
    "ValidatorUnavailable", "validate_glb",
    "WriteError", "write_atomic",
]
