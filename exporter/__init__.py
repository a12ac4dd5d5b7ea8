"""toon25d.exporter: a model's baked view grid as one glTF 2.0 `.glb` (the view grid and its glTF layout: docs/file-format.md).

One module per idea, each operation with an options dataclass of full defaults:

- `view_grid`   the grid of view rotations (`GridOptions`)
- `morph_basis` key-view targets, PCA correctives, cell weights (`MorphBasisOptions`)
- `layering`    depth -> node z (`LayeringOptions`)
- `bake`        every cell solved, the file's values and fidelity (`BakeOptions`)
- `write_glb`   the glTF layout (`GlbOptions`); `grid_extension` its root extension
- `export`      read + bake + write atomically (`ExportOptions`, `export_model`)
- `gltf_validator` the Khronos glTF-Validator through Node
"""
from .atomic_write import WriteError, write_atomic
from .bake import Bake, BakeOptions, bake
from .export import ExportOptions, ExportReport, export_bytes, export_model
from .gltf_validator import ValidatorUnavailable, validate_glb
from .grid_extension import NAME as EXTENSION_NAME
from .layering import LayeringOptions
from .morph_basis import MorphBasisOptions
from .view_grid import GridOptions, ViewGrid, view_grid
from .write_glb import GlbOptions, build_gltf, glb_bytes
