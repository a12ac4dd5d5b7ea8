"""Small array functions on 2D triangle meshes."""
import numpy as np
import scipy.sparse
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def triangle_signed_areas(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Signed areas, positive for counter-clockwise triangles.

    Parameters
    ----------
    vertices : (..., n, 2) array
    triangles : (F, 3) int array

    Returns
    -------
    areas : (..., F) array
    """
    a = vertices[..., triangles[:, 0], :]
    b = vertices[..., triangles[:, 1], :]
    c = vertices[..., triangles[:, 2], :]
    e1, e2 = b - a, c - a
    return 0.5 * (e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0])


def area_centroid(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted centroid of a triangle mesh (the default 2D anchor).

    Parameters
    ----------
    vertices : (..., n, 2) array
    triangles : (F, 3) int array

    Returns
    -------
    centroid : (..., 2) array
        Falls back to the vertex mean where the total area is zero.
    """
    areas = triangle_signed_areas(vertices, triangles)
    centers = vertices[..., triangles, :].mean(axis=-2)
    total = areas.sum(axis=-1, keepdims=True)
    safe = np.where(total == 0, 1.0, total)
    weighted = (areas[..., None] * centers).sum(axis=-2) / safe
    return np.where(total == 0, vertices.mean(axis=-2), weighted)


def triangle_adjacency(triangles: np.ndarray) -> np.ndarray:
    """Pairs of triangles that share an edge.

    Parameters
    ----------
    triangles : (F, 3) int array

    Returns
    -------
    pairs : (E, 2) int array
        Each interior edge once, as (f, g) with f < g.
    """
    F = len(triangles)
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    faces = np.tile(np.arange(F), 3)
    edges = np.sort(edges, axis=1)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, faces = edges[order], faces[order]
    same = np.all(edges[1:] == edges[:-1], axis=1)
    pairs = np.stack([faces[:-1][same], faces[1:][same]], axis=1)
    return np.sort(pairs, axis=1)


def vertex_components(n_vertices: int, triangles: np.ndarray) -> tuple[np.ndarray, int]:
    """Connected components of the vertices through triangles.

    Returns
    -------
    labels : (n,) int array
        Component index per vertex, numbered in order of first vertex.
    count : int
    """
    i = triangles[:, [0, 1, 2]].ravel()
    j = triangles[:, [1, 2, 0]].ravel()
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(n_vertices, n_vertices))
    count, labels = connected_components(graph, directed=False)
    # Renumber by first appearance so results do not depend on scipy's order.
    _, first = np.unique(labels, return_index=True)
    rank = np.argsort(np.argsort(first))
    return rank[labels], int(count)


def triangle_gradient_operator(rest: ArrayLike, triangles: ArrayLike) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
    """The sparse map from vertex positions to every triangle's 2x2 map from its rest shape.

    Parameters
    ----------
    rest : (n, 2) array
        Rest vertices.
    triangles : (F, 3) int array

    Returns
    -------
    G : (2F, n) sparse CSR matrix
        Row ``2f + c`` gives column c of ``J_f(P) = [p1 - p0, p2 - p0] E_f^-1``
        from the vertex coordinates P (one coordinate axis at a time).
    area : (F,) array
        Unsigned rest areas, the weights of ARAP energies.
    """
    rest = np.asarray(rest, dtype=float)
    triangles = np.asarray(triangles)
    n, F = len(rest), len(triangles)
    x0, x1, x2 = (rest[triangles[:, k]] for k in range(3))
    E = np.stack([x1 - x0, x2 - x0], axis=-1)  # (F, 2, 2), columns are edges
    E_inv = np.linalg.inv(E)
    D = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    Gl = D @ E_inv  # (F, 3, 2): J_f[r, c] = sum_k p_k[r] Gl[f, k, c]
    rows = (2 * np.arange(F)[:, None, None] + np.arange(2)[None, None, :]).repeat(3, axis=1)
    cols = np.broadcast_to(triangles[:, :, None], (F, 3, 2))
    G = scipy.sparse.csr_matrix((Gl.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * F, n))
    return G, np.abs(triangle_signed_areas(rest, triangles))
