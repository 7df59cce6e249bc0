"""The time loop's small dense kernels against numpy (issue 12).

The slab products of :mod:`vtts.timeloop` run six modes per pass with a remainder
loop; the paper case has 18 slab modes (no remainder), so the remainder paths are
checked here on every row count from 1 to 13. Tolerance: the forward error bound
of a sum of n products, |Σ − fl(Σ)| ≤ γ_n Σ|a_j u_j|, γ_n ≈ n ε (any order of
summation, which fast-math may choose).
"""

import numpy as np
import pytest

from vtts.timeloop import _cols_axpy, _rows_dot

EPS = np.finfo(float).eps


@pytest.mark.parametrize("rows", range(1, 14))
def test_rows_dot_is_the_matrix_vector_product(rows):
    rng = np.random.default_rng(rows)
    n, width = 37, 41  # the product uses the first n of width columns
    A = rng.standard_normal((rows, width))
    u = rng.standard_normal(width)
    out = np.full(rows, np.nan)
    _rows_dot(A, u, n, out)
    exact = A[:, :n] @ u[:n]
    bound = n * EPS * (np.abs(A[:, :n]) @ np.abs(u[:n]))
    assert np.all(np.abs(out - exact) <= bound)


@pytest.mark.parametrize("rows", range(1, 14))
def test_cols_axpy_is_the_scaled_transposed_product(rows):
    rng = np.random.default_rng(100 + rows)
    n, width, scale = 29, 33, 2.5e3
    A = rng.standard_normal((rows, width))
    t = rng.standard_normal(rows)
    out = np.full(n + 3, np.nan)  # only the first n are written
    _cols_axpy(A, t, scale, n, out[:n])
    exact = scale * (t @ A[:, :n])
    bound = (rows + 1) * EPS * scale * (np.abs(t) @ np.abs(A[:, :n]))
    assert np.all(np.abs(out[:n] - exact) <= bound)
    assert np.all(np.isnan(out[n:]))
