"""smooth_mode: the player's smooth mode against the exact solver at given views.

What `toon25d.runtime.Player` shows (the blend of the cells around a view, from the file) against
`toon25d.core` for the same view: per view, the largest distance of a visible part's vertex, as a
fraction of the model height (`toon25d.exporter.blend_cells.vertex_errors`, the measure of the
bake's own between-cell check). The player blends the file's cells itself, as every runtime does,
so this is an independent check of the exporter's blend (`toon25d.exporter.blend_cells`). The
benchmark of every sample (benchmarks/bench_between_cells.py) and the tests of the bake's own
between-cell check use it.
"""
import numpy as np

from toon25d.core import Model, euler_to_matrix, model_precompute
from toon25d.exporter.blend_cells import vertex_errors
from toon25d.runtime import Character, Player


def player_errors(character: Character, model: Model, views: np.ndarray, time: float = 0.0) -> np.ndarray:
    """(V,) largest visible vertex distance between the player and the solver, / model height.

    Parameters
    ----------
    character : toon25d.runtime.Character
    model : toon25d.core.Model
        The character's source.
    views : (V, 3) array
        Yaw, pitch, roll in degrees.
    time : float
    """
    player = Player(character)
    views = np.asarray(views, dtype=float)
    sol = model_precompute(model).evaluate(euler_to_matrix(views[:, 0], views[:, 1], views[:, 2]), time=time)
    H = character.height / character.model_scale
    out = np.zeros(len(views))
    for n, v in enumerate(views):
        f = player.update(*v, time)
        for i in range(character.part_count):
            if not f.visible[i] or sol.colors[n, i, 3] <= character.hidden_alpha:
                continue
            mine = f.placed_in_view(i) / character.model_scale
            out[n] = max(out[n], float(vertex_errors(mine[None], sol.shapes[i][n][None], H)[0]))
    return out
