"""The global–local–fatigue pipeline on the paper's case."""

import numpy as np
import pytest

from vtts import Scenario, run_pipeline
from vtts.fatigue import PSNCurve, goodman_amplitude, rainflow_life


@pytest.fixture(scope="module")
def paper():
    return run_pipeline(Scenario())


def test_summary_has_worst_clip_and_fr1_side_by_side(paper):
    s = paper.summary()
    for key in ("max_stress_mpa", "min_stress_mpa", "goodman_amplitude_mpa", "life_cycles",
                "life_days_paper_rule", "life_days_rainflow", "damage_per_vehicle"):  # fmt: skip
        assert np.isfinite(s[key]) and np.isfinite(s[f"{key}_FR1"])
    lives = paper.lives["life_days_rainflow"]
    assert s["worst_clip"] == lives.idxmin()
    assert s["life_days_rainflow"] == lives.min()
    assert s["min_life_days_rainflow_near_line"] == lives[[f"F{a}{i}" for a in "LR"
                                                           for i in range(1, 6)]].min()  # fmt: skip
    assert s["hot_spot"] == "rear arch, inner side"  # the paper's: inside the rear toe/arch


def test_fatigue_follows_the_hot_spot_history(paper):
    """FR1's numbers are Goodman / P–S–N / rainflow applied to its stress history."""
    sc = paper.scenario
    h = paper.local.stress_history["FR1"].to_numpy()
    curve = PSNCurve.from_fatigue(sc.fatigue)
    Sb = sc.material.ultimate_strength
    row = paper.lives.loc["FR1"]
    assert row["max_stress_mpa"] == pytest.approx(h.max() / 1e6)
    assert row["goodman_amplitude_mpa"] == pytest.approx(
        goodman_amplitude(h.max(), h.min(), Sb) / 1e6
    )
    rf = rainflow_life(h, Sb, curve, sc.traffic)
    assert row["life_days_rainflow"] == pytest.approx(rf.days)


def test_installed_clip_stress_in_the_papers_range(paper):
    """Installed hot-spot stress 1.0–1.1 GPa (paper: max 1050 MPa) and k_toe ≈ 1 kN/mm."""
    assert 1.0e9 <= paper.local.installed_stress <= 1.1e9
    assert paper.local.toe_stiffness == pytest.approx(1.0e6, rel=0.05)
    s = paper.summary()
    assert 1000 < s["max_stress_mpa_FR1"] < 1200
