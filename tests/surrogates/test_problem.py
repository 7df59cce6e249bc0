"""The problem dict: validation with clear messages, unit coordinates, sampling maps."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from surrogates import as_problem

K = [3e6, 2e7]
PROBLEM = {
    "names": ["speed_kmh", "slab.support_stiffness", "direction"],
    "bounds": [[60.0, 160.0], K, None],
    "levels": {"direction": ["FST->MRT", "MRT->FST"]},
    "scale": {"slab.support_stiffness": "log"},
}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"bounds": [[160.0, 60.0], K, None]}, r"'speed_kmh' = \[160.0, 60.0\].*low < high"),
        ({"bounds": [[60.0, 60.0], K, None]}, r"'speed_kmh'.*low < high"),
        ({"bounds": [[60.0, math.nan], K, None]}, r"'speed_kmh'.*finite"),
        ({"bounds": [[60.0, 160.0], [-1.0, 2e7], None]}, r"log-scaled 'slab.*low > 0"),
        ({"bounds": [[60.0, 160.0], None, None]}, r"'slab.support_stiffness' = None.*low, high"),
        ({"bounds": [[60.0, 160.0], K, [0, 1]]}, r"categorical 'direction'.*None"),
        ({"bounds": [[60.0, 160.0]]}, r"a list of 3 entries"),
        ({"names": ["a", "a", "b"]}, r"duplicates \['a'\]"),
        ({"levels": {"direction": []}}, r"'direction'.*non-empty list of unique strings"),
        ({"levels": {"wind": ["a"]}}, r"unknown parameter\(s\) \['wind'\]"),
        ({"scale": {"speed_kmh": "cubic"}}, r"'cubic'.*one of \['linear', 'log'\]"),
        ({"scale": {"direction": "log"}}, r"categorical input has no scale"),
        ({"groups": ["a", "b", "c"]}, r"unknown key\(s\) \['groups'\]"),
        ({"num_vars": 2}, r"num_vars.*must equal len\(names\) = 3"),
    ],
)
def test_bad_problem_is_refused_with_a_message_naming_it(change, message):
    with pytest.raises(ValueError, match=message):
        as_problem({**PROBLEM, **change})


def test_missing_levels_and_scale_default_to_continuous_linear():
    p = as_problem({"names": ["a"], "bounds": [[0, 2]]})
    assert p.scale == ("linear",)
    assert p.levels == (None,)


def test_to_dict_round_trips():
    p = as_problem(PROBLEM)
    assert as_problem(p.to_dict()) == p


def test_unit_coordinates_of_a_log_scaled_input_are_affine_in_log10():
    """u = (log10 k − log10 low) / (log10 high − log10 low): the geometric mean of
    the bounds sits at u = 1/2."""
    p = as_problem(PROBLEM)
    k_mid = math.sqrt(3e6 * 2e7)
    U = p.to_unit(
        {"speed_kmh": [110.0], "slab.support_stiffness": [k_mid], "direction": ["MRT->FST"]}
    )
    np.testing.assert_allclose(U, [[0.5, 0.5, 1.0]], rtol=1e-14)


def test_from_uniform_inverts_to_unit():
    p = as_problem(PROBLEM)
    u = np.random.default_rng(0).random((50, 3))
    frame = p.from_uniform(u)
    U = p.to_unit(frame)
    np.testing.assert_allclose(U[:, :2], u[:, :2], rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(U[:, 2], np.floor(2 * u[:, 2]))


def test_categorical_uniform_maps_to_equally_likely_levels():
    """floor(u L) on a uniform u gives each of L levels probability 1/L."""
    p = as_problem({"names": ["c"], "bounds": [None], "levels": {"c": ["a", "b", "c"]}})
    u = (np.arange(3000) + 0.5) / 3000
    counts = p.from_uniform(u[:, None])["c"].value_counts()
    assert counts.to_dict() == {"a": 1000, "b": 1000, "c": 1000}


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        (
            {"speed_kmh": [100.0], "slab.support_stiffness": [5e6], "direction": ["up"]},
            r"\['direction'\] = 'up' is not a level; allowed: \['FST->MRT', 'MRT->FST'\]",
        ),
        (
            {"speed_kmh": [np.nan], "slab.support_stiffness": [5e6], "direction": ["FST->MRT"]},
            r"\['speed_kmh'\] = nan at row\(s\) \[0\]",
        ),
        (
            {"speed_kmh": [100.0], "slab.support_stiffness": [0.0], "direction": ["FST->MRT"]},
            r"log-scaled, values must be > 0",
        ),
        (
            {"speed_kmh": [100.0], "direction": ["FST->MRT"]},
            r"missing parameter\(s\) \['slab.support_stiffness'\]",
        ),
        (
            {
                "speed_kmh": [100.0],
                "slab.support_stiffness": [5e6],
                "direction": ["FST->MRT"],
                "wind": [3.0],
            },
            r"unknown parameter\(s\) \['wind'\]",
        ),
    ],
)
def test_bad_table_is_refused_naming_the_column(frame, message):
    with pytest.raises(ValueError, match=message):
        as_problem(PROBLEM).to_unit(pd.DataFrame(frame))


def test_outside_bounds_is_reported_with_the_value_and_the_bounds():
    p = as_problem(PROBLEM)
    U = p.to_unit(
        {"speed_kmh": [200.0], "slab.support_stiffness": [5e6], "direction": ["FST->MRT"]}
    )
    with pytest.raises(ValueError, match=r"\['speed_kmh'\] = 200 is outside.*\[60.0, 160.0\]"):
        p.check_inside(U)
