"""Making per-triangle rotation angles consistent over a mesh (eq. 5's local step needs angles that
neighbouring triangles agree on)."""
import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order

from .mesh_geometry import triangle_adjacency


def unwrap_triangle_angles(theta: ArrayLike, triangles: np.ndarray) -> np.ndarray:
    """Unwrap polar angles so that neighbouring triangles differ by less than pi.

    The first triangle of each connected piece keeps its angle in [-pi, pi];
    a walk over the triangle adjacency moves every other angle by multiples
    of 2 pi to within pi of the triangle it was reached from.

    Parameters
    ----------
    theta : (K, F) array
        Angles in radians, one row per key view.
    triangles : (F, 3) int array

    Returns
    -------
    unwrapped : (K, F) array
    """
    theta = np.array(theta, dtype=float, copy=True)
    F = len(triangles)
    pairs = triangle_adjacency(triangles)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(F, F)).tocsr()
    done = np.zeros(F, dtype=bool)
    for start in range(F):
        if done[start]:
            continue
        order, pred = breadth_first_order(graph, start, directed=False, return_predecessors=True)
        done[order] = True
        for f in order[1:]:
            p = pred[f]
            theta[:, f] = theta[:, p] + _wrap(theta[:, f] - theta[:, p])
    return theta


def _wrap(a):
    """Angles into (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)
