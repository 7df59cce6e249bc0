"""Zhai's explicit two-step integration (Zhai 1996, Int. J. Numer. Meth. Eng. 39).

    X(n+1) = Xn + Ẋn Δt + (1/2 + ψ) Ẍn Δt² − ψ Ẍ(n−1) Δt²
    Ẋ(n+1) = Ẋn + (1 + φ) Ẍn Δt − φ Ẍ(n−1) Δt

with ψ = φ = 0 on the first step. Accelerations come from the equations of
motion at the predicted X, Ẋ, so no system is solved: the cost of a step is
one evaluation of the forces.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["Zhai", "amplification_matrix", "stability_limit", "integrate_linear"]


@dataclass(frozen=True)
class Zhai:
    """Method constants.

    Parameters
    ----------
    psi : float
        ψ, –. The paper's (and default) value is 1/2.
    phi : float
        φ, –. The paper's (and default) value is 1/2.
    """

    psi: float = 0.5
    phi: float = 0.5


def amplification_matrix(omega_dt: float, psi: float, phi: float) -> np.ndarray:
    """Amplification matrix of the scheme on ẍ = −ω²x, state (x, Δt ẋ, Δt² ẍ(n−1)).

    Its spectral radius ≤ 1 is the (undamped) stability condition.
    """
    w2 = omega_dt**2
    return np.array(
        [
            [1 - (0.5 + psi) * w2, 1.0, -psi],
            [-(1 + phi) * w2, 1.0, -phi],
            [-w2, 0.0, 0.0],
        ]
    )


def _radius(omega_dt: float, psi: float, phi: float) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(amplification_matrix(omega_dt, psi, phi)))))


@lru_cache(maxsize=64)
def stability_limit(psi: float = 0.5, phi: float = 0.5, tol: float = 1e-10) -> float:
    """Largest ωΔt with spectral radius ≤ 1 (2 for ψ = φ = 1/2), –.

    Found by scanning then bisecting the spectral radius of
    :func:`amplification_matrix`.
    """
    grid = np.linspace(1e-3, 4.0, 4001)
    stable = np.array([_radius(w, psi, phi) <= 1 + 1e-9 for w in grid])
    if stable.all():
        return float(grid[-1])
    hi = grid[np.argmin(stable)]
    lo = hi - (grid[1] - grid[0])
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _radius(mid, psi, phi) <= 1 + 1e-9 else (lo, mid)
    return float(lo)


def integrate_linear(M, C, K, force, x0, v0, dt, n_steps, psi=0.5, phi=0.5):
    """Integrate ``M ẍ + C ẋ + K x = f(t)`` (M diagonal, given as a vector) with Zhai.

    A plain-numpy reference implementation, used to test the method's order;
    the production loop in :mod:`vtts.timeloop` applies the same update.

    Parameters
    ----------
    M : ndarray, shape (n,)
        Diagonal masses.
    C, K : ndarray, shape (n, n)
        Damping and stiffness.
    force : callable
        ``f(t) -> ndarray (n,)``.
    x0, v0 : ndarray, shape (n,)
        Initial state.
    dt : float
        Time step, s.
    n_steps : int
        Number of steps.

    Returns
    -------
    t : ndarray, shape (n_steps + 1,)
    x : ndarray, shape (n_steps + 1, n)
    """
    x, v = np.array(x0, float), np.array(v0, float)
    a = (force(0.0) - C @ v - K @ x) / M
    a_prev = np.zeros_like(a)
    out = [x.copy()]
    for n in range(n_steps):
        p, f = (0.0, 0.0) if n == 0 else (psi, phi)
        x = x + v * dt + (0.5 + p) * a * dt**2 - p * a_prev * dt**2
        v = v + (1 + f) * a * dt - f * a_prev * dt
        a_prev = a
        a = (force((n + 1) * dt) - C @ v - K @ x) / M
        out.append(x.copy())
    return np.arange(n_steps + 1) * dt, np.array(out)
