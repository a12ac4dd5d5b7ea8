"""Per-view depths that keep the drawn stacking: the 3D anchors' depths, moved as little as needed.

Design notes
------------
* The paper stacks parts by their 3D anchors' depth. An artist stacks them by
  the drawing's order (later is nearer). The two disagree where parts sit on
  one another (eyes on a head: the eye's anchor can come out behind the
  head's centre) or at nearly the same depth.
* `drawn_depths` takes, in one key view, the anchors' depths ``z`` and the
  pairs of parts whose shapes overlap there, and finds the depths ``d``
  nearest to ``z`` (least squares) with ``d_b - d_a >= gap`` for every
  overlapping pair drawn ``a`` under ``b``. Parts that do not overlap keep
  their anchor depth: their drawn order is not visible, so it means nothing.
* The importer writes ``d - z`` as each view's depth offset. The solver adds
  the offsets, blended with the view weights, to the anchors' depth at every
  view: in a key view the stacking is as drawn; far from every key view (the
  top of a character drawn only from the sides) the anchors decide; between,
  the correction fades with the key view's weight.
* Solved with SciPy's SLSQP (a few dozen parts, a few dozen pairs: well under
  a millisecond a view), then one push in drawn order makes every constraint
  hold exactly, whatever SLSQP's tolerance left.
"""
import graphlib
from typing import Union

import numpy as np


def drawn_depths(z: np.ndarray, pairs: np.ndarray, gap: Union[float, np.ndarray]) -> np.ndarray:
    """The depths nearest to `z` that stack every overlapping pair as drawn.

    Parameters
    ----------
    z : (P,) array
        The parts' depths from their anchors (bigger is nearer), in drawn
        order (index 0 the back).
    pairs : (Q, 2) int array
        ``(a, b)``: part ``b`` is drawn over part ``a`` and their shapes
        overlap; no cycles.
    gap : float or (Q,) array
        The least depth between each pair (>= 0).

    Returns
    -------
    d : (P,) array
        ``d[b] - d[a] >= gap`` for every pair; ``d == z`` where `z` already
        satisfies every pair.
    """
    # scipy.optimize adds about 0.2 s to every load of toon25d.authoring (export-svg, the editor, the
    # mesher); only this step of an import uses it.
    from scipy.optimize import minimize  # noqa: PLC0415  heavy, loaded by the one step that needs it

    z = np.asarray(z, dtype=float)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    gap = np.broadcast_to(np.asarray(gap, dtype=float), (len(pairs),))
    if not len(pairs) or np.all(z[pairs[:, 1]] - z[pairs[:, 0]] >= gap):
        return z.copy()
    D = np.zeros((len(pairs), len(z)))
    D[np.arange(len(pairs)), pairs[:, 1]] = 1.0
    D[np.arange(len(pairs)), pairs[:, 0]] = -1.0
    result = minimize(lambda d: 0.5 * float((d - z) @ (d - z)), z, jac=lambda d: d - z, method="SLSQP",
                      constraints=[{"type": "ineq", "fun": lambda d: D @ d - gap, "jac": lambda d: D}],
                      options={"ftol": 1e-12, "maxiter": 200})
    d = result.x if np.all(np.isfinite(result.x)) else z.copy()
    # The push: from the back (a topological order of the pairs), each part at least its margin over
    # every overlapping part under it.
    over = {}
    for (a, b), g in zip(pairs, gap):
        over.setdefault(int(b), []).append((int(a), float(g)))
    for b in back_to_front(len(z), pairs):
        if b in over:
            d[b] = max(d[b], max(d[a] + g for a, g in over[b]))
    return d


def back_to_front(count: int, pairs: np.ndarray) -> list[int]:
    """The parts in an order where each pair's lower part comes first (`pairs` must have no cycle).

    Raises
    ------
    graphlib.CycleError
    """
    graph = {k: set() for k in range(count)}
    for a, b in np.asarray(pairs, dtype=np.int64).reshape(-1, 2):
        graph[int(b)].add(int(a))
    return list(graphlib.TopologicalSorter(graph).static_order())


def stacking_margins(z: np.ndarray, pairs: np.ndarray, later: np.ndarray, gap: float) -> np.ndarray:
    """The least depth each overlapping pair must keep: (Q,) array.

    A pair the anchors stack the other way round, or closer than `gap`
    (a tie included), needs `gap`: a tie in a key view would swap as soon as
    the view turns. A pair already in order by more keeps the whole margin it
    has, so only the pairs in the wrong order are corrected (a part that must
    come forward does not drag back a part that is rightly in front of a
    third), and a drawing whose anchors put every overlapping pair in order
    by `gap` or more is left exactly as it is.

    Parameters
    ----------
    z : (P,) array
    pairs : (Q, 2) int array
        ``(a, b)``: ``b`` drawn over ``a``.
    later : (Q,) bool array
        Whether ``b`` comes after ``a`` in the model's part order.
    gap : float
    """
    z = np.asarray(z, dtype=float)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    have = z[pairs[:, 1]] - z[pairs[:, 0]]
    wrong = (have < 0) | ((have == 0) & ~np.asarray(later, dtype=bool))
    return np.where(wrong, gap, np.maximum(have, gap))


def disagreeing_pairs(z: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """The pairs whose anchors stack them the other way round from the drawing: (k, 2) int array."""
    z = np.asarray(z, dtype=float)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return pairs[z[pairs[:, 1]] < z[pairs[:, 0]]]
