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
"""
import numpy as np

from toon25d.core import euler_to_matrix, model_precompute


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


__all__ = ["pick_cells", "file_cells", "solver_cells", "cell_time", "quaternion_angle", "gltf_to_blender"]
