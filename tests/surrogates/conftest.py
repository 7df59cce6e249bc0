"""Shared fixtures: the Ishigami function and small Latin-hypercube designs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import qmc

from surrogates import as_problem

# Ishigami & Homma (1990), a = 7, b = 0.1, inputs uniform on [-π, π]³; analytic
# indices from Sobol' & Levitan (1999) / Saltelli et al. (2008), Sec. 4.5.
ISHIGAMI_PROBLEM = {"names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}
ISHIGAMI_S1 = np.array([0.3139, 0.4424, 0.0])
ISHIGAMI_ST = np.array([0.5576, 0.4424, 0.2437])


def ishigami(X) -> np.ndarray:
    """f = sin x1 + 7 sin² x2 + 0.1 x3⁴ sin x1, for a frame with columns x1, x2, x3."""
    x = np.asarray(X[["x1", "x2", "x3"]], dtype=float)
    return np.sin(x[:, 0]) + 7.0 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])


def lhs(problem, n: int, seed: int):
    """n Latin-hypercube points of ``problem`` (categoricals balanced by floor(u L))."""
    p = as_problem(problem)
    u = qmc.LatinHypercube(d=p.dimension, seed=np.random.default_rng(seed)).random(n)
    return p.from_uniform(u)


@pytest.fixture(scope="session")
def ishigami_gp():
    """A squared-exponential GP on 200 LHS points of Ishigami (analytic function:
    the smoothest kernel is the right one; fitted once per session)."""
    from surrogates import GPSurrogate

    X = lhs(ISHIGAMI_PROBLEM, 200, seed=0)
    return GPSurrogate(ISHIGAMI_PROBLEM, nu=np.inf).fit(X, ishigami(X))
