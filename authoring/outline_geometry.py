"""Plain array functions on closed outlines (polygons as (m, 2) point arrays, no repeated last point)."""
from collections.abc import Sequence

import numpy as np

# Point-edge pairs compared at once: the (points, edges) temporaries stay near 32 MB each however
# long an outline is (every point's result is the same for any split of the points).
PAIRS_AT_ONCE = 2048 * 2048


def polygon_area(outline: np.ndarray) -> float:
    """Signed area of a closed polygon (positive when counter-clockwise).

    Parameters
    ----------
    outline : (m, 2) array

    Returns
    -------
    area : float
    """
    x, y = outline[:, 0], outline[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def counter_clockwise(outline: np.ndarray) -> np.ndarray:
    """The outline, reversed if needed so that it runs counter-clockwise.

    Parameters
    ----------
    outline : (m, 2) array

    Returns
    -------
    outline : (m, 2) array
    """
    outline = np.asarray(outline, dtype=float)
    return outline if polygon_area(outline) > 0 else outline[::-1].copy()


def resample_closed(outline: np.ndarray, count: int) -> np.ndarray:
    """Points evenly spaced by arc length along a closed polyline.

    Parameters
    ----------
    outline : (m, 2) array
        Dense closed polyline.
    count : int
        Number of points wanted.

    Returns
    -------
    points : (count, 2) array
        Starting at ``outline[0]``, in the same direction.
    """
    closed = np.vstack([outline, outline[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    targets = np.arange(count) * (s[-1] / count)
    x = np.interp(targets, s, closed[:, 0])
    y = np.interp(targets, s, closed[:, 1])
    return np.stack([x, y], axis=1)


def closed_arc_length(outline: np.ndarray) -> tuple[np.ndarray, float]:
    """Cumulative arc length at every point of a closed polyline, and the total.

    Parameters
    ----------
    outline : (m, 2) array

    Returns
    -------
    s : (m,) array
        0 at the first point.
    total : float
        Length including the closing edge.
    """
    closed = np.vstack([outline, outline[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    return s[:-1], float(s[-1])


def point_at_arc_length(outline: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Points at given arc lengths along a closed polyline (wrapping).

    Parameters
    ----------
    outline : (m, 2) array
    s : (q,) array
        Arc lengths from the first point; any real value (taken modulo the length).

    Returns
    -------
    points : (q, 2) array
    """
    closed = np.vstack([outline, outline[:1]])
    cum, total = closed_arc_length(outline)
    cum = np.append(cum, total)
    s = np.mod(np.asarray(s, dtype=float), total)
    return np.stack([np.interp(s, cum, closed[:, 0]), np.interp(s, cum, closed[:, 1])], axis=1)


def distance_to_loops(points: np.ndarray, loops: Sequence[np.ndarray]) -> np.ndarray:
    """Distance from each point to the nearest edge of any closed polyline.

    Parameters
    ----------
    points : (q, 2) array
    loops : list of (m_k, 2) arrays

    Returns
    -------
    distance : (q,) array
    """
    best = np.full(len(points), np.inf)
    for outline in loops:
        a = outline
        b = np.roll(outline, -1, axis=0)
        ab = b - a
        length2 = np.maximum((ab * ab).sum(-1), 1e-300)
        # Chunks keep the (q, m) temporaries small for big drawings.
        rows = _rows_at_once(len(a))
        for lo in range(0, len(points), rows):
            p = points[lo:lo + rows]
            ap = p[:, None, :] - a[None]
            t = np.clip((ap * ab).sum(-1) / length2, 0.0, 1.0)
            nearest = a[None] + t[..., None] * ab[None]
            d = np.linalg.norm(p[:, None, :] - nearest, axis=-1).min(axis=1)
            best[lo:lo + rows] = np.minimum(best[lo:lo + rows], d)
    return best


def _rows_at_once(edges):
    """Points to compare with `edges` edges at once: 2048, fewer for outlines longer than that."""
    return max(1, min(2048, PAIRS_AT_ONCE // max(1, edges)))


def inside_loops(points: np.ndarray, loops: Sequence[np.ndarray]) -> np.ndarray:
    """Even-odd point-in-polygon test against a set of closed polylines (an outline and its holes).

    Parameters
    ----------
    points : (q, 2) array
    loops : list of (m_k, 2) arrays

    Returns
    -------
    inside : (q,) bool array
    """
    count = np.zeros(len(points), dtype=np.int64)
    for outline in loops:
        ax, ay = outline[:, 0], outline[:, 1]
        bx, by = np.roll(ax, -1), np.roll(ay, -1)
        rows = _rows_at_once(len(outline))
        for lo in range(0, len(points), rows):
            x, y = points[lo:lo + rows, 0:1], points[lo:lo + rows, 1:2]
            crosses = (ay > y) != (by > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xcross = ax + (y - ay) * (bx - ax) / (by - ay)
            count[lo:lo + rows] += (crosses & (x < xcross)).sum(axis=1)
    return count % 2 == 1
