"""Independent reference: Euler–Bernoulli beam by cubic Hermite finite elements.

Used only by the tests, as the "direct-stiffness solution" the modal models are
checked against (Przemieniecki, Theory of Matrix Structural Analysis, §5).
"""

import numpy as np
import scipy.linalg


def hermite_beam(nodes, EI, m):
    """Global stiffness and consistent mass; DOFs (w, θ) per node."""
    n = len(nodes)
    K = np.zeros((2 * n, 2 * n))
    M = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        h = nodes[e + 1] - nodes[e]
        ke = EI / h**3 * np.array(
            [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
             [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
        )  # fmt: skip
        me = m * h / 420 * np.array(
            [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
             [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
        )  # fmt: skip
        idx = np.arange(2 * e, 2 * e + 4)
        K[np.ix_(idx, idx)] += ke
        M[np.ix_(idx, idx)] += me
    return K, M


def eigenfrequencies(nodes, EI, m, fixed_w=()):
    """Natural frequencies (rad/s) with w = 0 at the node indices in ``fixed_w``."""
    K, M = hermite_beam(nodes, EI, m)
    keep = np.setdiff1d(np.arange(K.shape[0]), 2 * np.asarray(fixed_w, int))
    lam = scipy.linalg.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(np.clip(lam, 0, None))


def static_on_springs(nodes, EI, springs, loads, fixed_w):
    """Static deflection w at every node: springs {node: k}, loads {node: P}."""
    K, _ = hermite_beam(nodes, EI, 1.0)
    f = np.zeros(K.shape[0])
    for i, k in springs.items():
        K[2 * i, 2 * i] += k
    for i, p in loads.items():
        f[2 * i] += p
    keep = np.setdiff1d(np.arange(K.shape[0]), 2 * np.asarray(fixed_w, int))
    u = np.zeros(K.shape[0])
    u[keep] = np.linalg.solve(K[np.ix_(keep, keep)], f[keep])
    return u[0::2]
