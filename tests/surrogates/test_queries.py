"""Queries: prediction tables, inverse queries against a closed-form life, rankings."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from surrogates import GPSurrogate, inverse_query, predict_table, ranking_table, sobol_indices
from tests.surrogates.conftest import ISHIGAMI_PROBLEM, lhs

TRACK = {
    "names": ["speed_kmh", "slab.support_stiffness", "direction"],
    "bounds": [[60.0, 160.0], [3e6, 2e7], None],
    "levels": {"direction": ["FST->MRT", "MRT->FST"]},
    "scale": {"slab.support_stiffness": "log"},
}


def log10_life(v, k, direction):
    """Made-up clip life, days: log10 L = 4.5 − 1.5 v/100 + 0.5 log10(k/1e7) + 0.1 δ,
    δ = 1 for MRT->FST."""
    delta = np.where(np.asarray(direction) == "MRT->FST", 1.0, 0.0)
    return 4.5 - 1.5 * np.asarray(v) / 100 + 0.5 * np.log10(np.asarray(k) / 1e7) + 0.1 * delta


def speed_for_life(target_days, k, delta):
    """Closed-form inverse: v with log10 L(v) = log10 T."""
    return 100 * (4.5 + 0.5 * math.log10(k / 1e7) + 0.1 * delta - math.log10(target_days)) / 1.5


@pytest.fixture(scope="module")
def life_gp():
    X = lhs(TRACK, 60, seed=3)
    life = 10 ** log10_life(X["speed_kmh"], X["slab.support_stiffness"], X["direction"])
    return GPSurrogate(TRACK, transform="log10", cap=1e6).fit(X, life)


def test_predict_table_back_transforms_median_and_interval(life_gp):
    q = {
        "speed_kmh": [100.0, 130.0],
        "slab.support_stiffness": [8e6, 8e6],
        "direction": ["FST->MRT", "MRT->FST"],
    }
    t = predict_table(life_gp, q)
    expected = 10 ** log10_life(q["speed_kmh"], q["slab.support_stiffness"], q["direction"])
    np.testing.assert_allclose(t["prediction"], expected, rtol=0.01)
    assert (t["lower"] < t["prediction"]).all() and (t["prediction"] < t["upper"]).all()
    np.testing.assert_allclose(t["prediction"], 10 ** t["z_mean"])
    assert not t["at_cap"].any()
    assert list(t.columns[:3]) == TRACK["names"]


@pytest.mark.parametrize(("k", "direction"), [(8e6, "FST->MRT"), (4e6, "MRT->FST")])
def test_inverse_query_highest_speed_matches_the_closed_form(life_gp, k, direction):
    """Highest speed with the lower 95 % bound of life >= 365 days equals the
    closed-form inverse of log10 L(v) (to the GP's error, < 0.5 km/h) and lies
    below it: the bound is under the median."""
    delta = 1.0 if direction == "MRT->FST" else 0.0
    exact = speed_for_life(365.0, k, delta)
    r = inverse_query(
        life_gp, "speed_kmh", 365.0, {"slab.support_stiffness": k, "direction": direction}
    )
    assert r.status == "crossing"
    assert r.value == pytest.approx(exact, abs=0.5)
    bound = life_gp.predict_quantile(
        {"speed_kmh": r.value, "slab.support_stiffness": k, "direction": direction}, 0.05
    )
    assert bound[0] == pytest.approx(365.0, rel=1e-6)
    stricter = inverse_query(
        life_gp,
        "speed_kmh",
        365.0,
        {"slab.support_stiffness": k, "direction": direction},
        level=0.999,
    )
    assert stricter.value < r.value


def test_inverse_query_reports_whole_range_and_none(life_gp):
    fixed = {"slab.support_stiffness": 8e6, "direction": "FST->MRT"}
    easy = inverse_query(life_gp, "speed_kmh", 1.0, fixed)
    assert easy.status == "whole_range" and easy.value == 160.0
    hard = inverse_query(life_gp, "speed_kmh", 1e5, fixed)
    assert hard.status == "none" and hard.value is None
    assert "fails already at speed_kmh = 60" in hard.message


def test_inverse_query_at_most_for_a_stress_limit():
    """kind="at_most": stress = 500 + 3 v MPa; the upper 95 % bound stays <= 800 MPa
    up to v = 100 km/h (closed form), a little below it."""
    problem = {"names": ["speed_kmh"], "bounds": [[60.0, 160.0]]}
    v = np.linspace(60, 160, 15)
    model = GPSurrogate(problem).fit({"speed_kmh": v}, 500 + 3 * v)
    r = inverse_query(model, "speed_kmh", 800.0, {}, kind="at_most")
    assert r.status == "crossing" and 99.5 < r.value <= 100.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("wind", 1.0, {}), r"parameter = 'wind' is not allowed"),
        (("direction", 1.0, {}), r"'direction' is not allowed: it is categorical"),
        (("speed_kmh", 1.0, {"direction": "FST->MRT"}), r"missing parameter.*support_stiffness"),
        (
            ("speed_kmh", 1.0, {"slab.support_stiffness": 1e9, "direction": "FST->MRT"}),
            r"\['slab.support_stiffness'\] = 1e\+09 is outside the declared bounds",
        ),
        (
            (
                "speed_kmh",
                1.0,
                {"slab.support_stiffness": 8e6, "direction": "FST->MRT", "speed_kmh": 100},
            ),
            r"fixed\['speed_kmh'\] is not allowed",
        ),
    ],
)
def test_inverse_query_bad_input(life_gp, args, message):
    with pytest.raises(ValueError, match=message):
        inverse_query(life_gp, *args)


def test_ranking_table_orders_by_total_index_per_output():
    """Ishigami: ST = 0.5576 > 0.4424 > 0.2437 → x1, x2, x3; a second output
    f = x3 ranks x3 first and the others (ST = 0) after it."""

    def ishigami_f(X):
        x = X.to_numpy(float)
        return np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])

    indices = {
        "ishigami": sobol_indices(ishigami_f, ISHIGAMI_PROBLEM, n=2**11),
        "x3_only": sobol_indices(lambda X: X["x3"].to_numpy(), ISHIGAMI_PROBLEM, n=2**11),
    }
    table = ranking_table(indices)
    ish = table[table.output == "ishigami"]
    assert list(ish.parameter) == ["x1", "x2", "x3"] and list(ish["rank"]) == [1, 2, 3]
    assert ish.distinct_from_next.iloc[0]  # 0.5576 vs 0.4424: resolved at n = 2^11
    x3 = table[table.output == "x3_only"]
    assert x3.parameter.iloc[0] == "x3" and x3.ST.iloc[0] == pytest.approx(1.0, abs=0.01)
    assert isinstance(table, pd.DataFrame) and len(table) == 6
