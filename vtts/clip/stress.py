"""Stress recovery: Gauss-point stresses extrapolated to the nodes and averaged.

In each element the 27 Gauss-point stresses are interpolated by the 27 Q2 shape
functions (the 3×3×3 Gauss points are unisolvent for Q2) and evaluated at the
element's nodes; nodal values are the mean over the elements sharing the node.
Stress tensors are stored in Voigt order ``(xx, yy, zz, yz, xz, xy)``.
"""

from __future__ import annotations

import numpy as np

from vtts.clip.fe import Q2Basis, lame

__all__ = ["nodal_stress", "von_mises", "principal"]


def gauss_stress(
    basis: Q2Basis, u: np.ndarray, youngs_modulus: float, poisson_ratio: float
) -> np.ndarray:
    """Voigt stress (E, Q, 6) at every Gauss point of ``u`` (3N,), Pa."""
    lam, mu = lame(youngs_modulus, poisson_ratio)
    ue = u.reshape(-1, 3)[basis.element_nodes]  # (E, 27, 3)
    H = np.einsum("eai,eqak->eqik", ue, basis.grad)  # ∂u_i/∂x_k at Gauss points
    eps = 0.5 * (H + H.swapaxes(2, 3))
    tr = np.trace(eps, axis1=2, axis2=3)
    sig = 2 * mu * eps + lam * tr[..., None, None] * np.eye(3)
    return np.stack(
        [sig[..., i, j] for i, j in ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))], axis=-1
    )


def nodal_stress(
    basis: Q2Basis, u: np.ndarray, youngs_modulus: float, poisson_ratio: float
) -> np.ndarray:
    """Nodal Cauchy stress ``σ = 2μ ε + λ tr(ε) I`` of the displacement ``u``.

    Parameters
    ----------
    basis : Q2Basis
        Gauss-point gradients of the mesh.
    u : ndarray, (3N,)
        Nodal displacement, m (interleaved per node).
    youngs_modulus, poisson_ratio : float
        E (Pa) and ν (–).

    Returns
    -------
    ndarray, (N, 6)
        Voigt stress at every node, Pa.
    """
    voigt = gauss_stress(basis, u, youngs_modulus, poisson_ratio)  # (E, Q, 6)
    # Gauss values -> element nodal values: solve values @ c = voigt (27 x 27 per component)
    ext = np.linalg.solve(basis.values, np.eye(basis.values.shape[0]))  # (27, Q)
    at_nodes = np.einsum("aq,eqc->eac", ext, voigt)  # (E, 27, 6)
    N = basis.n_nodes
    total = np.zeros((N, 6))
    count = np.zeros(N)
    np.add.at(total, basis.element_nodes.ravel(), at_nodes.reshape(-1, 6))
    np.add.at(count, basis.element_nodes.ravel(), 1.0)
    return total / count[:, None]


def von_mises(voigt: np.ndarray) -> np.ndarray:
    """von Mises stress ``sqrt(½[(σx-σy)² + (σy-σz)² + (σz-σx)²] + 3(τyz² + τxz² + τxy²))``, Pa."""
    s = np.asarray(voigt)
    return np.sqrt(
        0.5
        * (
            (s[..., 0] - s[..., 1]) ** 2
            + (s[..., 1] - s[..., 2]) ** 2
            + (s[..., 2] - s[..., 0]) ** 2
        )
        + 3.0 * (s[..., 3] ** 2 + s[..., 4] ** 2 + s[..., 5] ** 2)
    )


def principal(voigt: np.ndarray) -> np.ndarray:
    """Principal stresses ``σ1 ≥ σ2 ≥ σ3`` (..., 3), Pa."""
    s = np.asarray(voigt)
    T = np.empty(s.shape[:-1] + (3, 3))
    T[..., 0, 0], T[..., 1, 1], T[..., 2, 2] = s[..., 0], s[..., 1], s[..., 2]
    T[..., 1, 2] = T[..., 2, 1] = s[..., 3]
    T[..., 0, 2] = T[..., 2, 0] = s[..., 4]
    T[..., 0, 1] = T[..., 1, 0] = s[..., 5]
    return np.linalg.eigvalsh(T)[..., ::-1]
