"""GPSurrogate: estimator contract, scaling, categoricals, lives, bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone

from surrogates import (
    ExtrapolationWarning,
    GPSurrogate,
    SmallDesignWarning,
    SurrogateQualityWarning,
)
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, ishigami, lhs

TRACK = {
    "names": ["speed_kmh", "slab.support_stiffness", "direction"],
    "bounds": [[60.0, 160.0], [3e6, 2e7], None],
    "levels": {"direction": ["FST->MRT", "MRT->FST"]},
    "scale": {"slab.support_stiffness": "log"},
}


def track_response(X):
    """Smooth in speed and log stiffness, offset by direction (a made-up stress, MPa)."""
    v = X["speed_kmh"].to_numpy(float)
    k = X["slab.support_stiffness"].to_numpy(float)
    sign = np.where(X["direction"] == "FST->MRT", 1.0, -1.0)
    return 500.0 + 2.0 * v + 60.0 * np.log10(k / 1e6) + 15.0 * sign + 0.01 * (v - 110) ** 2


@pytest.fixture(scope="module")
def track_gp():
    X = lhs(TRACK, 60, seed=1)
    return GPSurrogate(TRACK).fit(X, track_response(X)), X


def test_estimator_contract(track_gp):
    """__init__ stores settings untouched; fit returns self; learnt attributes end in _."""
    model, X = track_gp
    params = model.get_params()
    assert params["problem"] is TRACK and params["nu"] == 2.5
    fresh = clone(model)
    assert not hasattr(fresh, "gpr_")
    assert fresh.fit(X, track_response(X)) is fresh
    assert {"gpr_", "kernel_", "problem_", "q2_loo_", "adequate_"} <= set(vars(fresh))


def test_refit_gives_the_same_bits(track_gp):
    model, X = track_gp
    again = clone(model).fit(X, track_response(X))
    np.testing.assert_array_equal(model.predict(X), again.predict(X))


def test_predict_shapes_and_sample_y(track_gp):
    model, X = track_gp
    Q = X.iloc[:5]
    mean = model.predict(Q)
    m2, std = model.predict(Q, return_std=True)
    m3, cov = model.predict(Q, return_cov=True)
    assert mean.shape == std.shape == (5,) and cov.shape == (5, 5)
    np.testing.assert_allclose(np.sqrt(np.diag(cov)), std, rtol=1e-6)  # round-off of k − kK⁻¹k
    np.testing.assert_array_equal(mean, m2)
    draws = model.sample_y(Q, n_samples=4000, random_state=1)
    assert draws.shape == (5, 4000)
    np.testing.assert_allclose(draws.mean(axis=1), mean, atol=4 * std.max() / math.sqrt(4000))


def test_smooth_response_is_learnt_from_60_points(track_gp):
    """The made-up stress is smooth in (speed, log k) with a direction offset: the
    surrogate should be near exact on fresh points, direction effect included."""
    model, _ = track_gp
    Xt = lhs(TRACK, 400, seed=7)
    assert model.q2_loo_ > 0.999 and model.adequate_
    assert model.score(Xt, track_response(Xt)) > 0.999


def test_two_level_categorical_is_one_indicator_feature(track_gp):
    model, _ = track_gp
    assert model.feature_names_ == ["speed_kmh", "slab.support_stiffness", "direction==MRT->FST"]


def test_three_level_categorical_is_one_hot_and_learns_each_level():
    """f = x + v[c], v = (0, 1, 3): a level-wise offset the one-hot features carry."""
    problem = {"names": ["x", "c"], "bounds": [[0, 1], None], "levels": {"c": ["a", "b", "d"]}}
    X = lhs(problem, 45, seed=2)
    offset = {"a": 0.0, "b": 1.0, "d": 3.0}
    f = X["x"] + X["c"].map(offset)
    model = GPSurrogate(problem).fit(X, f)
    assert model.feature_names_ == ["x", "c==a", "c==b", "c==d"]
    Q = pd.DataFrame({"x": [0.5] * 3, "c": ["a", "b", "d"]})
    np.testing.assert_allclose(model.predict(Q), [0.5, 1.5, 3.5], atol=0.02)


def test_infinite_lives_are_capped_on_the_log10_scale():
    """life = 10^(3 + 2x) days, infinite for x > 0.8, cap 1e5 days: the GP sees
    log10 life = 3 + 2x up to x = 0.8, then log10(cap) = 5."""
    problem = {"names": ["x"], "bounds": [[0, 1]]}
    x = np.linspace(0, 1, 30)
    life = np.where(x > 0.8, np.inf, 10 ** (3 + 2 * x))
    model = GPSurrogate(problem, transform="log10", cap=1e5).fit({"x": x}, life)
    assert model.n_capped_ == int(np.sum(x > 0.8))
    np.testing.assert_allclose(model.z_train_, np.where(x > 0.8, 5.0, 3 + 2 * x))
    np.testing.assert_array_equal(model.at_cap(model.z_train_), x > 0.8)
    np.testing.assert_allclose(model.predict({"x": [0.3, 0.95]}), [3.6, 5.0], atol=0.05)


def test_infinite_life_without_cap_is_refused():
    with pytest.raises(ValueError, match=r"infinite value\(s\).*declared cap"):
        GPSurrogate({"names": ["x"], "bounds": [[0, 1]]}, transform="log10").fit(
            {"x": np.linspace(0, 1, 12)}, np.r_[np.full(11, 100.0), np.inf]
        )


def test_nan_in_training_output_is_refused_before_fitting():
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    y = ishigami(X)
    y[[3, 17]] = np.nan
    with pytest.raises(ValueError, match=r"y is NaN at row\(s\) \[3, 17\].*drop failed samples"):
        GPSurrogate(ISHIGAMI_PROBLEM).fit(X, y)


def test_nan_in_training_input_is_refused_naming_the_column():
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    X.loc[5, "x2"] = np.nan
    with pytest.raises(ValueError, match=r"X\['x2'\] = nan at row\(s\) \[5\]"):
        GPSurrogate(ISHIGAMI_PROBLEM).fit(X, np.ones(40))


def test_too_few_samples_for_the_dimension_is_refused():
    X = lhs(ISHIGAMI_PROBLEM, 6, seed=0)
    with pytest.raises(ValueError, match=r"too few samples: n = 6 for d = 3.*n >= 7"):
        GPSurrogate(ISHIGAMI_PROBLEM).fit(X, ishigami(X))


@pytest.mark.filterwarnings("ignore::surrogates.SurrogateQualityWarning")
def test_fewer_than_ten_per_dimension_warns():
    X = lhs(ISHIGAMI_PROBLEM, 12, seed=0)
    with pytest.warns(SmallDesignWarning, match=r"n = 12 .* 10·d = 30"):
        GPSurrogate(ISHIGAMI_PROBLEM, n_restarts=0).fit(X, ishigami(X))


def test_training_point_outside_declared_bounds_is_refused():
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    X.loc[0, "x1"] = 4.0
    with pytest.raises(ValueError, match=r"X\['x1'\] = 4 is outside the declared bounds"):
        GPSurrogate(ISHIGAMI_PROBLEM).fit(X, np.ones(40))


def test_unknown_parameter_in_a_query_is_refused(track_gp):
    model, _ = track_gp
    q = {
        "speed_kmh": 120,
        "slab.support_stiffness": 8e6,
        "direction": "FST->MRT",
        "rail.mass": 60.0,
    }
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['rail.mass'\]"):
        model.predict(q)


def test_query_outside_declared_bounds_is_refused(track_gp):
    model, _ = track_gp
    q = {"speed_kmh": 200, "slab.support_stiffness": 8e6, "direction": "FST->MRT"}
    with pytest.raises(ValueError, match=r"\['speed_kmh'\] = 200 is outside the declared bounds"):
        model.predict(q)


def test_query_beyond_the_training_data_warns_or_raises():
    """Training speeds only 60–100 km/h inside declared 60–160: 150 km/h extrapolates."""
    X = lhs(TRACK, 40, seed=3)
    X["speed_kmh"] = 60 + (X["speed_kmh"] - 60) * 0.4
    y = track_response(X)
    q = {"speed_kmh": 150, "slab.support_stiffness": 8e6, "direction": "FST->MRT"}
    model = GPSurrogate(TRACK, n_restarts=0).fit(X, y)
    with pytest.warns(ExtrapolationWarning, match=r"'speed_kmh'.*outside the training data"):
        model.predict(q)
    strict = GPSurrogate(TRACK, n_restarts=0, extrapolation="raise").fit(X, y)
    with pytest.raises(ValueError, match=r"'speed_kmh'.*outside the training data range"):
        strict.predict(q)


def test_pure_noise_is_flagged_as_not_good_enough():
    """y independent of x: LOO Q² ≈ 0 < threshold → warning and adequate_ False."""
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    y = np.random.default_rng(0).standard_normal(40)
    with pytest.warns(SurrogateQualityWarning, match=r"Q² = .* below q2_threshold = 0.9"):
        model = GPSurrogate(ISHIGAMI_PROBLEM, n_restarts=1).fit(X, y)
    assert not model.adequate_ and model.q2_loo_ < 0.5


def test_deterministic_data_puts_noise_at_its_floor_without_a_warning(ishigami_gp):
    assert "noise_level at lower bound 1e-06" in ishigami_gp.at_bounds_
    X = lhs(TRACK, 40, seed=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = GPSurrogate(TRACK, n_restarts=0).fit(X, track_response(X))
    assert "noise_level at lower bound 1e-06" in model.at_bounds_


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"nu": 3.0}, r"nu = 3.0 is not allowed"),
        ({"noise_bounds": (1.0, 1e-6)}, r"noise_bounds = .* 0 < low < high"),
        ({"transform": "sqrt"}, r"transform = 'sqrt' is not allowed"),
        ({"cap": 10.0}, r"cap = 10.0 is not allowed with transform 'identity'"),
        ({"extrapolation": "ignore"}, r"extrapolation = 'ignore' is not allowed"),
    ],
)
def test_bad_settings_are_refused_at_fit(settings, message):
    X = lhs(ISHIGAMI_PROBLEM, 40, seed=0)
    with pytest.raises(ValueError, match=message):
        GPSurrogate(ISHIGAMI_PROBLEM, **settings).fit(X, ishigami(X))


@pytest.mark.filterwarnings("ignore::surrogates.SurrogateQualityWarning")
def test_select_picks_the_squared_exponential_on_an_analytic_function():
    """Ishigami is analytic: the log marginal likelihood should prefer ν = ∞."""
    X = lhs(ISHIGAMI_PROBLEM, 100, seed=0)
    model = GPSurrogate(ISHIGAMI_PROBLEM, nu="select", n_restarts=0).fit(X, ishigami(X))
    lml = model.log_marginal_likelihood_by_nu_
    assert model.nu_ == math.inf and lml["inf"] > lml["2.5"] > lml["1.5"]
