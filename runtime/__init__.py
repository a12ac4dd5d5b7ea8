"""toon25d.runtime: the reference player of toon25d `.glb` files (docs/file-format.md: the runtime contract every player follows).

It reads only the file: it never imports `toon25d.core` or `toon25d.exporter`
(a test checks this), so everything it needs is in the file.

- `load_character`: a `.glb` into numpy arrays (`Character`); any problem is one
  located `LoadError`.
- `Player`: per frame, a view (yaw, pitch, roll or a matrix), a time and a mode
  ("smooth" or "limited") into every part's values (`Frame`).
- `Renderer`: draws frames with moderngl, morphing on the GPU; `Offscreen`
  renders without a window (EGL); `ImageRenderer` makes PNGs and turntables.
- `toon25d.runtime.viewer_window`: the interactive pyglet viewer.

Modules, one idea each: `glb_container`, `json_at`, `gltf_data`, `load`
(reading); `view_cells`, `frame_update` (the per-frame math, no GL, over the
file's rules in `toon25d.file_format`: angles, grid axes, the pose timeline,
sRGB, the part table); `gpu_layout`, `shaders`,
`renderer`, `view_camera`, `offscreen`, `gl_context` (drawing); `images`,
`atomic_files`, `bench`, `view_controls`, `pyglet_window`, `viewer_window` (tools).
"""
from toon25d.file_format.angles import canonical_angles, euler_to_matrix, matrix_angles
from toon25d.file_format.key_view import KeyViewRecord
from toon25d.file_format.named_views import NAMED_VIEWS

from .character import Camera, Character, PartMesh, PoseTables
from .errors import LoadError
from .frame_update import MODES, Frame, Player
from .gl_context import RenderError, headless_context
from .images import ImageRenderer, RenderOptions
from .load import load_bytes, load_character
from .offscreen import Offscreen
from .renderer import Renderer
from .view_camera import ViewCamera

__all__ = [
    "NAMED_VIEWS", "Camera", "Character", "Frame", "ImageRenderer", "KeyViewRecord", "LoadError", "MODES", "Offscreen",
    "PartMesh", "Player", "PoseTables", "RenderError", "RenderOptions", "Renderer", "ViewCamera", "canonical_angles",
    "euler_to_matrix", "headless_context", "load_bytes", "load_character", "matrix_angles",
]
