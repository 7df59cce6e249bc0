"""Nonlinear Hertz wheel–rail contact (spec §1.3).

Pj = (δj / G)^(3/2) if δj > 0 else 0,   δj = Zwj − Zr(xwj) − Z0(xwj)
"""

from __future__ import annotations

import numpy as np

__all__ = ["hertz_constant", "hertz_force", "hertz_compression", "hertz_stiffness"]

_TREADS = {"worn": (3.86, 0.115), "conical": (4.57, 0.149)}


def hertz_constant(tread: str, wheel_radius: float) -> float:
    """G = c R^(−e) × 1e-8, m/N^(2/3) (worn: c = 3.86, e = 0.115; conical: 4.57, 0.149)."""
    if tread not in _TREADS:
        raise ValueError(f"contact.tread = {tread!r} is not allowed: one of {sorted(_TREADS)}")
    c, e = _TREADS[tread]
    return c * wheel_radius ** (-e) * 1e-8


def hertz_force(delta, G: float):
    """P = (δ/G)^1.5 for δ > 0 else 0, N."""
    delta = np.asarray(delta, float)
    return np.where(delta > 0, (np.maximum(delta, 0) / G) ** 1.5, 0.0)


def hertz_compression(force, G: float):
    """δ = G P^(2/3), m — the inverse of :func:`hertz_force` for P ≥ 0."""
    return G * np.asarray(force, float) ** (2.0 / 3.0)


def hertz_stiffness(force, G: float):
    """Linearised contact stiffness dP/dδ = 1.5 P^(1/3) / G, N/m."""
    return 1.5 * np.asarray(force, float) ** (1.0 / 3.0) / G
