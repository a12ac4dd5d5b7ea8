"""character: what the player knows of a file, as plain numpy arrays (no GL).

`load_character` (in `load.py`) fills these from a `.glb`; everything the
per-frame update and the renderer need is here and nothing else is read.
Shapes use P parts, C cells, T = the most morph targets of any part.
"""
from dataclasses import dataclass, field

import numpy as np

from .view_cells import GridAxes


@dataclass(frozen=True)
class PartMesh:
    """One part's mesh.

    Attributes
    ----------
    name : str
    rest : (n, 2) float array
        The rest shape relative to the anchor (scene units).
    triangles : (F, 3) int array
        Vertex indices into `rest`.
    targets : (T_i, n, 2) float array
        Morph target deltas: key views, then correctives.
    target_names : list of str
    translucent : bool
        The material's alphaMode is BLEND.
    alpha_mode : str
        The material's alphaMode ("OPAQUE", "BLEND" or "MASK").
    base_weights : (T_i,) float array
        The mesh's default morph weights (``mesh.weights``; empty when absent).
    info : dict
        The part's raw entry of the extension's ``parts`` (checked), for display.
    vertex_colors : (n, 4) float array or None
        The mesh's ``COLOR_0`` as sRGB, straight alpha (alpha 1 for a VEC3), which the
        part's color multiplies; None without one.
    """

    name: str
    rest: np.ndarray
    triangles: np.ndarray
    targets: np.ndarray
    target_names: list
    translucent: bool
    alpha_mode: str = "OPAQUE"
    base_weights: np.ndarray = field(default_factory=lambda: np.zeros(0))
    info: dict = field(default_factory=dict)
    vertex_colors: np.ndarray = None


@dataclass(frozen=True)
class PoseTables:
    """One pose's baked view tables.

    Attributes
    ----------
    name : str
    time : float
    translation : (C, P, 3) float array
        Anchor x, y and layer z (scene units, root-node frame).
    roll : (C, P) float array
        The part nodes' rotation about +Z, radians.
    visible : (C, P) bool array
        Scale 1 (True) or 0 (False).
    weights : (C, P, T) float array
        Morph weights, zero-padded past each part's target count.
    colors : (C, P, 4) float array
        sRGB, straight alpha (the color table).
    view_weights : (C, K_p) float array
        Eq. 3 weights of this pose's key views at every cell.
    key_views : list of int
        Indices into `Character.key_views` of this pose's key views.
    animation : int
        The glTF animation that holds the pose's cells.
    animation_name : str or None
        That animation's name.
    """

    name: str
    time: float
    translation: np.ndarray
    roll: np.ndarray
    visible: np.ndarray
    weights: np.ndarray
    colors: np.ndarray
    view_weights: np.ndarray
    key_views: list
    animation: int = -1
    animation_name: str = None


@dataclass(frozen=True)
class Camera:
    """The file's orthographic camera.

    Attributes
    ----------
    xmag, ymag : float
        Half width and half height of the view volume (scene units).
    znear, zfar : float
    world : (4, 4) float array
        The camera node's world matrix (camera to scene).
    """

    xmag: float
    ymag: float
    znear: float
    zfar: float
    world: np.ndarray


@dataclass(frozen=True)
class Character:
    """A loaded file: meshes, the grid, the view tables, the camera.

    Attributes
    ----------
    name : str
    height : float
        The base-view drawing's height (scene units).
    model_scale : float
        Scene units per model (source) unit.
    grid : GridAxes
    cell_count : int
    hidden_alpha : float
    layer_spacing : float
    parts : list of PartMesh
    key_views : list of KeyViewRecord
    poses : list of PoseTables
    loop : bool
    duration : float
    root_translation, root_scale : (3,) float arrays
        The root node's TRS parts (its rotation is the in-plane roll at run time).
    camera : Camera
    max_targets : int
        T.
    fidelity : dict
        The file's ``fidelity`` record (may be empty).
    extension : dict
        The raw TOON25D_view_grid extension (checked), less its ``parts`` (each
        `PartMesh.info` has its entry), for display.
    file_size : int
        Bytes of the ``.glb`` (0 when unknown).
    extensions_used, extensions_required : list of str
        The glTF document's ``extensionsUsed`` and ``extensionsRequired``.
    """

    name: str
    height: float
    model_scale: float
    grid: GridAxes
    cell_count: int
    hidden_alpha: float
    layer_spacing: float
    parts: list
    key_views: list
    poses: list
    loop: bool
    duration: float
    root_translation: np.ndarray
    root_scale: np.ndarray
    camera: Camera
    max_targets: int
    fidelity: dict = field(default_factory=dict)
    extension: dict = field(default_factory=dict)
    file_size: int = 0
    extensions_used: list = field(default_factory=list)
    extensions_required: list = field(default_factory=list)

    @property
    def part_count(self) -> int:
        return len(self.parts)

    @property
    def triangle_count(self) -> int:
        return sum(len(p.triangles) for p in self.parts)

    @property
    def vertex_count(self) -> int:
        return sum(len(p.rest) for p in self.parts)
