"""As-rigid-as-possible deformation of a 2D mesh with pinned vertices, factored once.

Design notes
------------
* Energy: ``sum_f area_f ||J_f(P) - R_f||_F^2`` over triangles, J_f the 2x2
  map from the rest triangle, R_f the nearest rotation to it (Sorkine & Alexa's
  local-global iteration; Igarashi et al.'s handles are the pinned vertices).
* The normal matrix ``L = G^T W G`` depends only on the rest mesh and which
  vertices are pinned: `arap_deform_precompute` factors its free block once
  (sparse LU), and every `solve` (a drag of a handle, an outline matched onto
  the mesh) is then back-substitutions only.
* The first global step uses the identity for every R_f: that is the rest
  shape plus the harmonic (cotangent) extension of the pinned vertices'
  displacements, which is exact for any affine motion of the pins; the
  iterations then remove shear and stretch.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike
import scipy.sparse
import scipy.sparse.linalg

from toon25d.core import polar_2x2, triangle_gradient_operator, triangle_signed_areas


@dataclass
class ArapDeform:
    """The factored ARAP system of one rest mesh with a fixed set of pinned vertices.

    Attributes
    ----------
    rest : (n, 2) array
    triangles : (F, 3) int array
    pinned : (p,) int array
    free : (m,) int array
    """

    rest: np.ndarray
    triangles: np.ndarray
    pinned: np.ndarray
    free: np.ndarray
    _gradient: object
    _weighted_gradient_t: object
    _coupling: object
    _factor: object

    def solve(self, pinned_positions: np.ndarray, iterations: int = 20, initial: Optional[np.ndarray] = None) -> np.ndarray:
        """Vertices with the pinned ones placed and the rest as rigid as possible.

        Parameters
        ----------
        pinned_positions : (p, 2) array
            Where the pinned vertices go, in the order of `pinned`.
        iterations : int
            Local-global rounds after the first (harmonic) solve.
        initial : (n, 2) array, optional
            A starting shape (say, the previous frame of a drag) instead of the
            harmonic solve.

        Returns
        -------
        vertices : (n, 2) array
        """
        pinned_positions = np.asarray(pinned_positions, dtype=float)
        n, F = len(self.rest), len(self.triangles)
        P = np.empty((n, 2))
        P[self.pinned] = pinned_positions
        if len(self.free) == 0:
            return P
        if initial is None:
            maps = np.broadcast_to(np.eye(2), (F, 2, 2))
            P = self._global(maps, P)
        else:
            P = np.array(initial, dtype=float)
            P[self.pinned] = pinned_positions
        for _ in range(int(iterations)):
            J = (self._gradient @ P).reshape(F, 2, 2).transpose(0, 2, 1)  # J[f, r, c]
            theta, _ = polar_2x2(J)
            c, s = np.cos(theta), np.sin(theta)
            R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
            P = self._global(R, P)
        return P

    def _global(self, maps, P):
        """Best fit of every triangle to its target map with the pinned vertices held."""
        F = len(self.triangles)
        # Solve layout: row 2f + c, column r holds maps[f, r, c].
        target = np.ascontiguousarray(np.asarray(maps).transpose(0, 2, 1)).reshape(2 * F, 2)
        rhs = self._weighted_gradient_t @ target
        out = P.copy()
        out[self.free] = self._factor(rhs[self.free] - self._coupling @ P[self.pinned])
        return out


def arap_deform_precompute(rest: np.ndarray, triangles: np.ndarray, pinned: ArrayLike) -> ArapDeform:
    """Factor the ARAP system of a rest mesh for a set of pinned vertices.

    Parameters
    ----------
    rest : (n, 2) array
        Rest vertices, counter-clockwise triangles.
    triangles : (F, 3) int array
    pinned : (p,) int array-like
        Vertices whose positions every `solve` sets. Every connected piece of
        the mesh needs one at least: a piece without any has a singular system.

    Returns
    -------
    deform : ArapDeform

    Raises
    ------
    ValueError
        No vertex pinned, or a pinned index out of range.
    """
    rest = np.asarray(rest, dtype=float)
    triangles = np.asarray(triangles, dtype=np.int64)
    pinned = np.unique(np.asarray(pinned, dtype=np.int64))
    n = len(rest)
    if len(pinned) == 0:
        raise ValueError("arap_deform_precompute: pin at least one vertex")
    if pinned[0] < 0 or pinned[-1] >= n:
        raise ValueError(f"arap_deform_precompute: pinned vertex out of range 0..{n - 1}")
    G, area = triangle_gradient_operator(rest, triangles)
    GtW = (G.T @ scipy.sparse.diags(np.repeat(area, 2))).tocsr()
    L = (GtW @ G).tocsc()
    free = np.setdiff1d(np.arange(n), pinned)
    factor = None
    if len(free):
        lu = scipy.sparse.linalg.splu(L[free][:, free].tocsc())
        factor = lu.solve
    return ArapDeform(rest=rest, triangles=triangles, pinned=pinned, free=free, _gradient=G,
                      _weighted_gradient_t=GtW, _coupling=L[free][:, pinned].tocsr(), _factor=factor)


def flipped_triangles(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Indices of triangles that are clockwise or degenerate in a shape.

    Returns
    -------
    flipped : (k,) int array
    """
    return np.flatnonzero(triangle_signed_areas(vertices, triangles) <= 0)
