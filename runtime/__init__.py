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
(reading); `angles`, `view_cells`, `pose_timeline`, `part_table`,
`frame_update` (the per-frame math, no GL); `gpu_layout`, `shaders`,
`renderer`, `view_camera`, `offscreen`, `gl_context` (drawing); `images`,
`atomic_files`, `bench`, `view_controls`, `viewer_window` (tools).
"""
from .angles import NAMED_VIEWS, canonical_angles, euler_to_matrix, matrix_angles
from .character import Camera, Character, KeyView, PartMesh, PoseTables
from .errors import LoadError
from .frame_update import MODES, Frame, Player
from .gl_context import RenderError, headless_context
from .images import ImageRenderer, RenderOptions
from .load import load_bytes, load_character
from .offscreen import Offscreen
from .renderer import Renderer
from .view_camera import ViewCamera
