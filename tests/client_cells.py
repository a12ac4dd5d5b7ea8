"""What a glTF client must show at a grid cell, for the real-client tests (three.js, Blender).

A client plays a pose's animation at ``(k + 0.5) * cellDuration`` seconds and shows cell k. Two
references, both in the glTF scene frame (the root node's frame; scene units, y up):

* `file_cells`: the values the file stores for those cells, read through the hardened loader
  (`toon25d.runtime.load_character`): node translation, rotation (quaternion x, y, z, w), scale,
  morph weights and the placed vertices ``translation + Rz(rotation) @ (rest + sum w_t target_t)``
  with z the layer. A client that plays the file right matches these to float32 rounding.
* `solver_cells`: the exact solver's vertices for the same views (placed, scaled to scene units).
  The file is within its own ``fidelity.maxError`` of these at every cell.

Both leave out parts hidden in the cell (node scale 0), which a client may collapse or drop.

`CLIENT_MODELS` names what the client tests play: every sample, the SVG sample pebble, and any
model or drawing listed in the environment variable ``TOON25D_CLIENT_MODELS`` (paths separated by
``os.pathsep``), so that a model nobody here has seen goes through three.js and Blender with
``TOON25D_CLIENT_MODELS=/path/a.toon.json:/path/b.svg bash tools/test.sh tests/test_client_*.py``.
"""
import atexit
import functools
import os
import shutil
import tempfile

import numpy as np

from toon25d.core import euler_to_matrix, model_precompute

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEBBLE = os.path.join(REPO, "samples", "drawings", "pebble.svg")
SAMPLE_NAMES = ["ghost", "chick", "mouse", "cat", "turtle", "robot", "parade"]


def _extra_models():
    """{name: path} of the models in TOON25D_CLIENT_MODELS (name: the file's stem)."""
    out = {}
    for path in filter(None, os.environ.get("TOON25D_CLIENT_MODELS", "").split(os.pathsep)):
        stem = os.path.basename(path)
        for suffix in (".toon.json", ".json", ".svg"):
            if stem.endswith(suffix):
                stem = stem[: -len(suffix)]
                break
        out[f"extra-{stem}"] = os.path.abspath(path)
    return out


EXTRA_MODELS = _extra_models()
CLIENT_MODELS = SAMPLE_NAMES + ["pebble"] + list(EXTRA_MODELS)
_FOLDER = tempfile.mkdtemp(prefix="toon25d-client-tests-")
atexit.register(shutil.rmtree, _FOLDER, True)


@functools.lru_cache(maxsize=None)
def client_model(name):
    """(source model, exported .glb path, default options) of a name in `CLIENT_MODELS`."""
    from sample_files import sample_glb, sample_model
    from toon25d.exporter import export_model

    if name in SAMPLE_NAMES:
        return sample_model(name), sample_glb(name)
    path = PEBBLE if name == "pebble" else EXTRA_MODELS[name]
    if path.endswith(".svg"):
        from toon25d.authoring import import_drawing
        model = import_drawing(path).model
    else:
        from toon25d.core import read_model
        model = read_model(path)
    out = os.path.join(_FOLDER, f"{name}.glb")
    export_model(model, out)
    return model, out


def pick_cells(character, count, seed):
    """Seeded cell indices of pose 0's grid, plus the cells nearest each key view (sorted, unique)."""
    rng = np.random.default_rng(seed)
    cells = set(int(k) for k in rng.choice(character.cell_count, size=min(count, character.cell_count),
                                           replace=False))
    g = character.grid
    for kv in character.key_views:
        cells.add(int(g.limited(kv.yaw, kv.pitch, kv.roll)[0][0]))
    return sorted(cells)


def file_cells(character, pose, cells):
    """The file's values at `cells` of pose `pose`.

    Returns
    -------
    values : dict
        ``translation`` (N, P, 3), ``rotation`` (N, P, 4) quaternions x, y, z, w, ``scale`` (N, P, 3),
        ``weights`` list of P (N, T_i) arrays, ``vertices`` list of P (N, n_i, 3) arrays (scene units,
        root frame), ``visible`` (N, P) bool.
    """
    tables = character.poses[pose]
    cells = np.asarray(cells, dtype=int)
    roll = tables.roll[cells]  # (N, P) radians
    rotation = np.zeros(roll.shape + (4,))
    rotation[..., 2], rotation[..., 3] = np.sin(roll / 2.0), np.cos(roll / 2.0)
    visible = tables.visible[cells]
    scale = np.repeat(visible[..., None].astype(float), 3, axis=-1)
    translation = tables.translation[cells]
    weights, vertices = [], []
    for i, part in enumerate(character.parts):
        T = len(part.targets)
        w = tables.weights[cells, i, :T]
        weights.append(w)
        shape = part.rest[None] + (np.tensordot(w, part.targets, axes=1) if T else 0.0)  # (N, n, 2)
        c, s = np.cos(roll[:, i])[:, None], np.sin(roll[:, i])[:, None]
        x = c * shape[..., 0] - s * shape[..., 1] + translation[:, i, None, 0]
        y = s * shape[..., 0] + c * shape[..., 1] + translation[:, i, None, 1]
        z = np.broadcast_to(translation[:, i, None, 2], x.shape)
        vertices.append(np.stack([x, y, z], axis=-1))
    return {"translation": translation, "rotation": rotation, "scale": scale, "weights": weights,
            "vertices": vertices, "visible": visible}


def solver_cells(model, character, pose, cells):
    """The exact solver's placed vertices at `cells` of pose `pose`, scene units: list of P (N, n_i, 2)."""
    angles = [character.grid.cell_angles(int(k)) for k in cells]
    R = np.stack([euler_to_matrix(*a) for a in angles])
    sol = model_precompute(model).evaluate(R, time=character.poses[pose].time)
    return [s * character.model_scale for s in sol.shapes]


def visible_parts(character, model, cells, name):
    """Every (pose, part) of a file at `cells` where the part is shown somewhere, with both references.

    Yields
    ------
    pose : int
    i : int
        The part's index.
    shown : (N,) bool
        The cells where part i is shown (node scale 1).
    ref : dict
        `file_cells` of the pose.
    exact : list of (N, n_i, 2) arrays
        `solver_cells` of the pose.
    where : str
        ``"<name> pose <p> part '<part>'"``, for messages.
    """
    for pose in range(len(character.poses)):
        ref = file_cells(character, pose, cells)
        exact = solver_cells(model, character, pose, cells)
        for i, part in enumerate(character.parts):
            shown = ref["visible"][:, i]
            if shown.any():
                yield pose, i, shown, ref, exact, f"{name} pose {pose} part {part.name!r}"


def cell_time(k, cell_duration=1.0):
    """The time a client samples cell k at (the middle of the cell)."""
    return (k + 0.5) * cell_duration


def quaternion_angle(q1, q2):
    """Angle in radians between two unit quaternions (either sign), elementwise over the last axis."""
    d = np.abs(np.sum(np.asarray(q1) * np.asarray(q2), axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))


def gltf_to_blender(points):
    """glTF (x, y, z), y up, to Blender (x, -z, y), z up: (..., 3) -> (..., 3)."""
    p = np.asarray(points, dtype=float)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


__all__ = ["pick_cells", "file_cells", "solver_cells", "visible_parts", "cell_time", "quaternion_angle", "gltf_to_blender"]
