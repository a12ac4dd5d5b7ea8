"""The weight schemes the paper compares eq. (3) against (its section 5.2).

None of them sees the camera's roll, which is the paper's point: key views that
differ only by roll get the same weights whatever the current roll is.
"""
import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull, Delaunay, QhullError

from .rotation import matrix_to_euler
from .tol import tol


def camera_directions(R: ArrayLike) -> np.ndarray:
    """Unit vectors from the model toward the camera, in model space: (N, 3, 3) -> (N, 3).

    The camera looks down its -z, so the viewer sits along ``R^T e_z``.
    """
    return np.asarray(R, dtype=float)[..., 2, :]


def _dedupe(points, scale):
    """Indices of the first of each group of points closer than `scale` to each other."""
    keep = []
    for i, p in enumerate(points):
        if not any(np.linalg.norm(points[k] - p) < scale for k in keep):
            keep.append(i)
    return np.array(keep)


def _barycentric_in_simplices(points, simplices, queries):
    """Weights (Q, P) of each query in the first simplex (triangle in 2D) holding it, else None rows."""
    Q = len(queries)
    w = np.full((Q, len(points)), np.nan)
    for s in simplices:
        a, b, c = points[s]
        T = np.stack([b - a, c - a], axis=1)
        if abs(np.linalg.det(T)) < 1e-12:
            continue
        uv = np.linalg.solve(T, (queries - a).T).T
        bary = np.column_stack([1 - uv.sum(1), uv])
        inside = np.all(bary >= -1e-9, axis=1) & np.isnan(w[:, 0])
        w[inside] = 0.0
        w[np.ix_(inside, s)] = bary[inside]
    return w


def _nearest_on_segments(points, queries):
    """Weights (Q, P) of the closest point on the polyline hull of 2 or more collinear-ish points."""
    Q, P = len(queries), len(points)
    best = np.full(Q, np.inf)
    w = np.zeros((Q, P))
    for i in range(P):
        for k in range(i + 1, P):
            a, b = points[i], points[k]
            ab = b - a
            t = np.clip(((queries - a) @ ab) / (ab @ ab), 0.0, 1.0)
            d = np.linalg.norm(queries - (a + t[:, None] * ab), axis=1)
            better = d < best
            best[better] = d[better]
            w[better] = 0.0
            w[better, i] = 1 - t[better]
            w[better, k] = t[better]
    return w


def rivers_weights(R: ArrayLike, key_rotations: ArrayLike) -> np.ndarray:
    """Rivers et al.: barycentric weights in a Delaunay triangulation of the key views' (yaw, pitch).

    Outside the triangulation the nearest point of its edges is used. Key
    views with the same yaw and pitch cannot be told apart: the first of them
    takes all their weight.

    Parameters
    ----------
    R : (N, 3, 3) array
    key_rotations : (K, 3, 3) array

    Returns
    -------
    w : (N, K) array
    """
    R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
    ky, kp, _ = matrix_to_euler(np.asarray(key_rotations).reshape(-1, 3, 3))
    qy, qp, _ = matrix_to_euler(R)
    keys = np.column_stack([ky, kp])
    queries = np.column_stack([qy, qp])
    return _planar_scheme(keys, queries, scale=1e-3)


def _planar_scheme(keys, queries, scale):
    keep = _dedupe(keys, scale)
    pts = keys[keep]
    if len(pts) == 1:
        wk = np.ones((len(queries), 1))
    else:
        wk = None
        if len(pts) >= 3:
            try:
                tri = Delaunay(pts)
                wk = _barycentric_in_simplices(pts, tri.simplices, queries)
            except QhullError:
                wk = None
        outside = np.ones(len(queries), dtype=bool) if wk is None else np.isnan(wk[:, 0])
        if wk is None:
            wk = np.zeros((len(queries), len(pts)))
        if outside.any():
            wk[outside] = _nearest_on_segments(pts, queries[outside])
    w = np.zeros((len(queries), len(keys)))
    w[:, keep] = wk
    return w


def rademacher_weights(R: ArrayLike, key_rotations: ArrayLike) -> np.ndarray:
    """Rademacher: barycentric weights on the convex hull of the key camera directions.

    The current camera direction's ray is intersected with the hull's
    triangles; with fewer than four distinct directions the hull is flat and
    the ray is projected onto the directions' plane (or line).

    Parameters
    ----------
    R : (N, 3, 3) array
    key_rotations : (K, 3, 3) array

    Returns
    -------
    w : (N, K) array
    """
    R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
    keys = camera_directions(np.asarray(key_rotations).reshape(-1, 3, 3))
    dirs = camera_directions(R)
    keep = _dedupe(keys, 1e-6)
    pts = keys[keep]
    Q = len(dirs)
    wk = np.full((Q, len(pts)), np.nan)
    if len(pts) >= 4:
        try:
            hull = ConvexHull(pts)
            for s in hull.simplices:
                T = pts[s].T  # columns a, b, c: d * t = a ba + b bb + c bc
                if abs(np.linalg.det(T)) < 1e-12:
                    continue
                coef = np.linalg.solve(T, dirs.T).T  # (Q, 3)
                inside = np.all(coef >= -1e-9, axis=1) & (coef.sum(1) > 0) & np.isnan(wk[:, 0])
                wk[inside] = 0.0
                wk[np.ix_(inside, s)] = coef[inside] / coef[inside].sum(1, keepdims=True)
        except QhullError:
            pass
    missing = np.isnan(wk[:, 0])
    if missing.any():
        if len(pts) == 1:
            wk[missing] = 1.0
        else:
            # Flat key set: work in its best-fit plane.
            center = pts.mean(0)
            _, _, vt = np.linalg.svd(pts - center)
            basis = vt[:2].T
            wk[missing] = _planar_scheme((pts - center) @ basis, (dirs[missing] - center) @ basis, scale=1e-9)
    w = np.zeros((Q, len(keys)))
    w[:, keep] = wk
    return w


def koyama_weights(R: ArrayLike, key_rotations: ArrayLike, alpha: float = -4.0) -> np.ndarray:
    """Koyama et al.: weights from the angle between the current and key view directions.

    ``phi_j = angle(d, d_j) ^ alpha``; key views whose directions coincide with
    the current one share the weight equally (so roll-only key views blend
    equally, as the paper's figure shows).

    Returns
    -------
    w : (N, K) array
    """
    R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
    keys = camera_directions(np.asarray(key_rotations).reshape(-1, 3, 3))
    dirs = camera_directions(R)
    cosang = np.clip(dirs @ keys.T, -1.0, 1.0)
    angle = np.arccos(cosang)
    at_key = angle < tol.key_view
    phi = np.where(at_key, 1.0, angle) ** alpha
    hit = at_key.any(axis=1)
    phi = np.where(hit[:, None], at_key.astype(float), phi)
    return phi / phi.sum(axis=1, keepdims=True)
