"""Sobol' indices: analytic Ishigami, GP surrogate, metamodel uncertainty,
categorical sampling, convergence rate, flags and refusals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from surrogates import (
    GPSurrogate,
    SurrogateQualityError,
    as_problem,
    sobol_convergence,
    sobol_indices,
    sobol_indices_metamodel,
    sobol_sample,
)
from surrogates.sobol import _flags
from tests.surrogates.conftest import (
    ISHIGAMI_PROBLEM,
    ISHIGAMI_S1,
    ISHIGAMI_ST,
    ishigami,
    lhs,
)


def test_ishigami_analytic_function_through_salib_within_0_01():
    """Plain SALib path on the analytic Ishigami function (Ishigami & Homma 1990):
    S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437."""
    df = sobol_indices(ishigami, ISHIGAMI_PROBLEM, n=2**13, seed=0)
    assert list(df.index) == ["x1", "x2", "x3"]
    assert list(df.columns) == ["S1", "S1_conf", "ST", "ST_conf", "flag"]
    np.testing.assert_allclose(df.S1, ISHIGAMI_S1, atol=0.01)
    np.testing.assert_allclose(df.ST, ISHIGAMI_ST, atol=0.01)
    assert (df.flag == "").all()


def test_ishigami_gp_on_200_lhs_points_within_0_03(ishigami_gp):
    """A GP fitted on 200 LHS points (squared exponential: Ishigami is analytic)
    reproduces the analytic indices within 0.03."""
    df = sobol_indices(ishigami_gp, ISHIGAMI_PROBLEM, n=2**12, seed=0)
    np.testing.assert_allclose(df.S1, ISHIGAMI_S1, atol=0.03)
    np.testing.assert_allclose(df.ST, ISHIGAMI_ST, atol=0.03)


def test_same_seed_same_bits(ishigami_gp):
    a = sobol_indices(ishigami_gp, ISHIGAMI_PROBLEM, n=2**10, seed=4)
    b = sobol_indices(ishigami_gp, ISHIGAMI_PROBLEM, n=2**10, seed=4)
    pd.testing.assert_frame_equal(a, b)


def test_metamodel_intervals_contain_the_analytic_indices_and_add_gp_error(ishigami_gp):
    """Indices over GP posterior realisations × bootstrap (Le Gratiet et al. 2014):
    the pooled 95 % intervals contain the analytic values and are at least as wide
    as the Monte Carlo-only ones at the same n."""
    n = 2**11
    mm = sobol_indices_metamodel(
        ishigami_gp, ISHIGAMI_PROBLEM, n=n, seed=0, realisations=32, bootstrap=10, n_support=512
    )
    assert ((mm.S1_lo <= ISHIGAMI_S1) & (ISHIGAMI_S1 <= mm.S1_hi)).all()
    assert ((mm.ST_lo <= ISHIGAMI_ST) & (ISHIGAMI_ST <= mm.ST_hi)).all()
    assert (mm.S1_sd_gp > 0).all() and (mm.ST_sd_gp > 0).all()
    assert mm.attrs["captured_variance"] > 0.95
    plain = sobol_indices(ishigami_gp, ISHIGAMI_PROBLEM, n=n, seed=0)
    np.testing.assert_allclose(mm.S1, plain.S1, atol=0.03)
    assert (mm.ST_conf >= 0.9 * plain.ST_conf).all()


def test_categorical_input_sampled_by_level_three_level_offset():
    """f = x + v[c], x ~ U(0, 1), c uniform on 3 levels with v = (0, 1, 2):
    Var = 1/12 + 2/3, S_x = (1/12)/Var = 1/9, S_c = 8/9, additive (S1 = ST)."""
    problem = {"names": ["x", "c"], "bounds": [[0, 1], None], "levels": {"c": ["a", "b", "d"]}}

    def f(X):
        return X["x"].to_numpy() + X["c"].map({"a": 0.0, "b": 1.0, "d": 2.0}).to_numpy()

    df = sobol_indices(f, problem, n=2**12, seed=1)
    np.testing.assert_allclose(df.S1, [1 / 9, 8 / 9], atol=0.01)
    np.testing.assert_allclose(df.ST, [1 / 9, 8 / 9], atol=0.01)


def test_sobol_sample_levels_balanced_and_log_scale_log_uniform():
    """log-scaled k on [1e6, 1e8] is log-uniform: log10 k ~ U(6, 8), mean 7, var 1/3;
    each of two levels appears in half the rows."""
    problem = {
        "names": ["k", "c"],
        "bounds": [[1e6, 1e8], None],
        "levels": {"c": ["p", "q"]},
        "scale": {"k": "log"},
    }
    X = sobol_sample(problem, 2**12, seed=0)
    assert len(X) == 2**12 * 4
    lk = np.log10(X["k"].to_numpy(float))
    assert lk.min() >= 6 and lk.max() <= 8
    assert lk.mean() == pytest.approx(7.0, abs=0.01)
    assert lk.var() == pytest.approx(1 / 3, abs=0.01)
    assert (X["c"] == "p").mean() == pytest.approx(0.5, abs=0.01)


def test_convergence_of_the_bootstrap_interval_at_least_monte_carlo_rate():
    """Half-widths of the bootstrap intervals on analytic Ishigami shrink at least as
    n^(-1/2): fitted log-log slope <= -0.4; the errors shrink with them."""
    ns = (2**8, 2**9, 2**10, 2**11, 2**12, 2**13)
    table = sobol_convergence(ishigami, ISHIGAMI_PROBLEM, ns=ns, seed=2)
    for param, group in table.groupby("parameter"):
        slope = np.polyfit(np.log(group["n"]), np.log(group["ST_conf"]), 1)[0]
        assert slope <= -0.4, (param, slope)
    last = table[table.n == ns[-1]]
    first = table[table.n == ns[0]]
    err_last = np.abs(last.ST.to_numpy() - ISHIGAMI_ST).max()
    err_first = np.abs(first.ST.to_numpy() - ISHIGAMI_ST).max()
    assert err_last < err_first and err_last < 0.01


def test_flags_mark_indices_outside_unit_interval_beyond_their_interval():
    flags = _flags(
        S1_lo=np.array([-0.20, -0.05, 0.30, 1.02]),
        S1_hi=np.array([-0.10, 0.05, 0.40, 1.10]),
        ST_lo=np.array([0.10, 0.00, 0.10, 1.01]),
        ST_hi=np.array([0.20, 0.10, 0.20, 1.20]),
    )
    assert flags[0] == "S1 < 0 beyond its interval"
    assert flags[1] == ""  # negative estimate, but 0 inside the interval
    assert flags[2] == "S1 > ST beyond both intervals"
    assert flags[3] == "S1 > 1 beyond its interval; ST > 1 beyond its interval"


def test_inadequate_surrogate_is_refused_unless_overridden():
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    y = np.random.default_rng(1).standard_normal(40)
    with pytest.warns(UserWarning):
        model = GPSurrogate(ISHIGAMI_PROBLEM, n_restarts=0).fit(X, y)
    with pytest.raises(SurrogateQualityError, match=r"Q² = .* below its threshold 0.9"):
        sobol_indices(model, ISHIGAMI_PROBLEM, n=2**8)
    with pytest.raises(SurrogateQualityError):
        sobol_indices_metamodel(model, ISHIGAMI_PROBLEM, n=2**8)
    df = sobol_indices(model, ISHIGAMI_PROBLEM, n=2**8, allow_inadequate=True)
    assert len(df) == 3


def test_problem_with_other_names_than_the_model_is_refused(ishigami_gp):
    other = {"names": ["a", "b", "c"], "bounds": [[-np.pi, np.pi]] * 3}
    with pytest.raises(ValueError, match=r"the model was fitted on \['x1', 'x2', 'x3'\]"):
        sobol_indices(ishigami_gp, other, n=2**8)


def test_sample_size_not_a_power_of_two_is_refused():
    with pytest.raises(ValueError, match=r"n = 1000 is not allowed: a power of two"):
        sobol_indices(ishigami, ISHIGAMI_PROBLEM, n=1000)


def test_problem_validation_runs_before_sampling():
    with pytest.raises(ValueError, match=r"low < high"):
        sobol_indices(ishigami, {"names": ["x1"], "bounds": [[1, 0]]})
    assert as_problem(ISHIGAMI_PROBLEM).dimension == 3
