"""Fatigue of the elastic bar (spec §3, issue 3 item 4): Goodman, P–S–N, life rules."""

import math

import numpy as np
import pytest
import rainflow

from vtts.fatigue import (
    WHEELSETS_PER_CAR,
    PSNCurve,
    cycles_per_day,
    goodman_amplitude,
    paper_rule_life,
    rainflow_life,
    vehicles_per_day,
)
from vtts.scenario import Fatigue, Material, Traffic

MPA = 1e6
S_B = Material().ultimate_strength  # 1274 MPa, GB/T 1222 minimum for 60Si2Mn
CURVE = PSNCurve.from_fatigue(Fatigue())
PAPER_CYCLES = 1_093_956.4  # paper: 681.22 MPa -> 1,093,956.4 cycles


# ------------------------------------------------------------------ Goodman
def test_goodman_paper_case_1050_535_mpa():
    """Spec §3: S_a = 257.5, S_m = 792.5 MPa, S_b = 1274 MPa.

    By hand: S_eq = 257.5 / (1 − 792.5/1274) = 257.5 / 0.3779435 = 681.3188 MPa.
    The paper prints 681.22 MPa (0.0145 % lower): that is the same formula with
    S_m/S_b rounded to 0.622 (257.5/0.378 = 681.217), i.e. S_b = 792.5/0.622 =
    1274.12 MPa, checked in the second assertion.
    """
    s_eq = goodman_amplitude(1050 * MPA, 535 * MPA, S_B)
    assert s_eq == pytest.approx(681.3188 * MPA, rel=1e-6)
    assert goodman_amplitude(1050 * MPA, 535 * MPA, 792.5 / 0.622 * MPA) == pytest.approx(
        681.22 * MPA, abs=0.005 * MPA
    )


def test_goodman_zero_mean_is_the_amplitude():
    assert goodman_amplitude(100 * MPA, -100 * MPA, S_B) == pytest.approx(100 * MPA, rel=1e-15)


@pytest.mark.parametrize(("smax", "smin"), [(1300.0, 1274.0), (1274.0, 1274.0), (1500.0, 1100.0)])
def test_goodman_rejects_mean_at_or_above_ultimate_strength(smax, smin):
    mean = 0.5 * (smax + smin)
    with pytest.raises(ValueError, match=rf"S_m = {mean:g} MPa.*S_b = 1274 MPa"):
        goodman_amplitude(smax * MPA, smin * MPA, S_B)


def test_goodman_rejects_swapped_stresses_and_bad_strength():
    with pytest.raises(ValueError, match="stress_max = 500 MPa is below stress_min = 600 MPa"):
        goodman_amplitude(500 * MPA, 600 * MPA, S_B)
    with pytest.raises(ValueError, match="ultimate_strength"):
        goodman_amplitude(500 * MPA, 400 * MPA, 0.0)


# ------------------------------------------------------------------- P–S–N
def test_psn_default_curve_passes_through_the_papers_point():
    """Spec §3: a − 2.83329 b = 6.03900, so 681.22 MPa → 1 093 956.4 cycles (±0.1 %)."""
    assert CURVE.cycles(681.22 * MPA) == pytest.approx(PAPER_CYCLES, rel=1e-3)
    assert (CURVE.a, CURVE.b, CURVE.survival) == (40.03845, 12.0, 0.95)


def test_psn_amplitude_inverts_cycles():
    S = np.array([150.0, 400.0, 681.22, 1000.0]) * MPA
    assert CURVE.amplitude(CURVE.cycles(S)) == pytest.approx(S, rel=1e-13)
    for s in S:
        assert CURVE.amplitude(CURVE.cycles(float(s))) == pytest.approx(float(s), rel=1e-13)
    assert CURVE.cycles(CURVE.amplitude(5e6)) == pytest.approx(5e6, rel=1e-13)


def test_psn_zero_amplitude_is_infinite_life_and_back():
    assert CURVE.cycles(0.0) == math.inf
    assert CURVE.amplitude(math.inf) == 0.0
    assert np.array_equal(CURVE.cycles(np.array([0.0, 0.0])), [math.inf, math.inf])


def test_psn_slope_is_b_in_log_log():
    """log10 N(S) − log10 N(10 S) = b for the power law."""
    ratio = CURVE.cycles(50 * MPA) / CURVE.cycles(500 * MPA)
    assert math.log10(ratio) == pytest.approx(CURVE.b, rel=1e-12)


def test_psn_bad_input_is_refused():
    with pytest.raises(ValueError, match="amplitude must be >= 0 Pa"):
        CURVE.cycles(-1.0)
    with pytest.raises(ValueError, match="cycles must be > 0"):
        CURVE.amplitude(0.0)
    with pytest.raises(ValueError, match="b = -1"):
        PSNCurve(a=40.0, b=-1.0)
    with pytest.raises(ValueError, match="survival"):
        PSNCurve(a=40.0, b=12.0, survival=1.0)


# --------------------------------------------------------- paper's life rule
def test_paper_traffic_gives_8160_cycles_per_day():
    """Spec §3: 4 wheelsets × 6 cars × 20 trains/h × 17 h/day = 8160 cycles/day."""
    assert WHEELSETS_PER_CAR == 4
    assert vehicles_per_day(Traffic()) == 2040
    assert cycles_per_day(Traffic()) == 8160


def test_paper_fatigue_chain_from_the_papers_amplitude():
    """Paper: 681.22 MPa → 1 093 956 cycles (±0.1 %) → 134 days (4.47 months of 30 d).

    Life rule with S_eq given: amplitude 681.22 MPa is a zero-mean cycle ±681.22.
    """
    life = paper_rule_life(681.22 * MPA, -681.22 * MPA, S_B, CURVE, Traffic())
    assert life.amplitude == pytest.approx(681.22 * MPA, rel=1e-15)
    assert life.cycles == pytest.approx(PAPER_CYCLES, rel=1e-3)
    assert life.days == pytest.approx(PAPER_CYCLES / 8160, rel=1e-3)  # 134.06 d
    assert round(life.days) == 134
    assert life.days / 30 == pytest.approx(4.47, abs=0.005)
    assert life.years == pytest.approx(life.days / 365, rel=1e-15)


def test_paper_fatigue_chain_from_stresses_1050_535_mpa():
    """Smax = 1050, Smin = 535, S_b = 1274 MPa, 6 cars, 20 trains/h, 17 h/day.

    Exact Goodman gives 681.3188 MPa (paper 681.22, see the Goodman test); the
    default curve then gives N = 10^(40.03845 − 12 log10 681.3188) = 1 092 058
    cycles: 0.17 % below the paper's 1 093 956 because b = 12 multiplies the
    0.0145 % amplitude difference. Life 1 092 058 / 8160 = 133.83 d → 134 days.
    """
    life = paper_rule_life(1050 * MPA, 535 * MPA, S_B, CURVE, Traffic())
    assert life.amplitude == pytest.approx(681.3188 * MPA, rel=1e-6)
    assert life.cycles == pytest.approx(1_092_058, rel=1e-5)
    assert life.cycles_per_day == 8160
    assert life.days == pytest.approx(133.83, abs=0.005)
    assert round(life.days) == 134


def test_paper_rule_zero_range_is_infinite_life():
    life = paper_rule_life(800 * MPA, 800 * MPA, S_B, CURVE, Traffic())
    assert life.amplitude == 0.0
    assert life.cycles == math.inf and life.days == math.inf


# ---------------------------------------------------------------- rainflow
# ASTM E1049-85 §5.4.4 example, in units: -2, 1, -3, 5, -1, 3, -4, 4, -2 (points A…I)
ASTM = np.array([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0])
# Hand count (rules of §5.4.4, X = latest range, Y = previous range, S = start):
#  read C: X=|C−B|=4 ≥ Y=|B−A|=3, Y holds S  → A–B half cycle, range 3, mean −0.5
#  read D: X=8 ≥ Y=|C−B|=4, Y holds S        → B–C half cycle, range 4, mean −1
#  read E, F: X < Y; read G: X=|G−F|=7 ≥ Y=|F−E|=4 → E–F full cycle, range 4, mean 1
#  then X=|G−D|=9 ≥ Y=|D−C|=8, Y holds S     → C–D half cycle, range 8, mean 1
#  read H, I: X < Y; end of data → D–G, G–H, H–I half cycles:
#                                  ranges 9, 8, 6, means 0.5, 0, 1
#  totals: range 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5 (the standard's table)
# (range, mean, count, start point, end point), in units
HAND = [
    (3, -0.5, 0.5, 0, 1),
    (4, -1.0, 0.5, 1, 2),
    (4, 1.0, 1.0, 4, 5),
    (8, 1.0, 0.5, 2, 3),
    (9, 0.5, 0.5, 3, 6),
    (8, 0.0, 0.5, 6, 7),
    (6, 1.0, 0.5, 7, 8),
]
BASE, UNIT = 500 * MPA, 50 * MPA  # stress = 500 MPa + 50 MPa × ASTM value


def _hand_damage():
    d = 0.0
    for rng, mean, count, *_ in HAND:
        sa, sm = 0.5 * rng * UNIT, BASE + mean * UNIT
        s_eq_mpa = sa / (1 - sm / S_B) / MPA  # Goodman, spec §3
        d += count / 10 ** (CURVE.a - CURVE.b * math.log10(s_eq_mpa))
    return d


def test_rainflow_astm_e1049_example_matches_hand_count():
    """Rainflow of the ASTM E1049-85 example vs the hand count above, then Miner."""
    life = rainflow_life(BASE + UNIT * ASTM, S_B, CURVE, Traffic())
    t = life.cycles
    got = t[["range_mpa", "mean_mpa", "count", "i_start", "i_end"]].to_numpy()
    want = np.array([(r * 50, 500 + m * 50, c, i, j) for r, m, c, i, j in HAND])
    assert np.allclose(got, want, rtol=0, atol=1e-9)
    totals = t.groupby("range_mpa")["count"].sum().to_dict()
    assert totals == {150.0: 0.5, 200.0: 1.5, 300.0: 0.5, 400.0: 1.0, 450.0: 0.5}
    assert life.damage_per_vehicle == pytest.approx(_hand_damage(), rel=1e-12)
    assert life.vehicles == pytest.approx(1 / _hand_damage(), rel=1e-12)
    assert life.days == pytest.approx(life.vehicles / 2040, rel=1e-15)
    assert t.damage.sum() == pytest.approx(life.damage_per_vehicle, rel=1e-15)


def test_rainflow_of_a_densely_sampled_history_keeps_the_hand_count():
    """The ASTM history sampled 10× between turning points with plateaus added:
    same cycles, and the indices point at the turning samples."""
    dense = [ASTM[0]]
    turning = [0]
    for a, b in zip(ASTM[:-1], ASTM[1:], strict=True):
        dense += list(np.linspace(a, b, 11)[1:])
        turning.append(len(dense) - 1)
    dense = np.array(dense)
    dense = np.insert(dense, turning[3] + 1, [5.0, 5.0])  # plateau at the 5 peak
    life = rainflow_life(BASE + UNIT * dense, S_B, CURVE, Traffic())
    sparse = rainflow_life(BASE + UNIT * ASTM, S_B, CURVE, Traffic())
    cols = ["range_mpa", "mean_mpa", "count"]
    assert np.allclose(life.cycles[cols], sparse.cycles[cols], rtol=0, atol=1e-9)
    assert dense[life.cycles.i_start].tolist() == ASTM[sparse.cycles.i_start].tolist()
    assert life.damage_per_vehicle == pytest.approx(sparse.damage_per_vehicle, rel=1e-12)


def test_rainflow_prefilter_equals_the_package_on_a_raw_noisy_series():
    rng = np.random.default_rng(1)
    x = np.round(rng.normal(600, 80, 3000), 0)  # rounded: many repeated samples
    got = rainflow_life(x * MPA, S_B, CURVE, Traffic()).cycles
    ref = np.array([c[:3] for c in rainflow.extract_cycles(x)])
    ref = ref[ref[:, 0] > 0]  # the package may report zero-range half cycles
    assert np.allclose(got[["range_mpa", "mean_mpa", "count"]].to_numpy(), ref, atol=1e-9)


def test_rainflow_four_equal_wheelset_pulses_equal_the_paper_rule():
    """Invariant: a pass with 4 identical pulses Smin → Smax → Smin is 8 half
    cycles = 4 cycles, so the rainflow life equals N / (4 × vehicles per day)."""
    t = np.linspace(0.0, 4.0, 4001)
    pulses = np.sin(math.pi * t) ** 2  # 4 pulses of 0 → 1 → 0
    history = 535 * MPA + (1050 - 535) * MPA * pulses
    rf = rainflow_life(history, S_B, CURVE, Traffic())
    paper = paper_rule_life(1050 * MPA, 535 * MPA, S_B, CURVE, Traffic())
    assert rf.cycles["count"].sum() == pytest.approx(4.0)
    assert rf.days == pytest.approx(paper.days, rel=1e-12)


@pytest.mark.parametrize("history", [np.full(500, 700 * MPA), np.array([700 * MPA]), np.array([])])
def test_rainflow_zero_range_history_is_infinite_life(history):
    life = rainflow_life(history, S_B, CURVE, Traffic())
    assert life.damage_per_vehicle == 0.0
    assert life.vehicles == math.inf and life.days == math.inf and life.years == math.inf
    assert len(life.cycles) == 0


def test_rainflow_refuses_mean_above_ultimate_strength_and_bad_histories():
    with pytest.raises(ValueError, match="S_m = 1300 MPa.*S_b = 1274 MPa"):
        rainflow_life(np.array([1250.0, 1350.0, 1250.0]) * MPA, S_B, CURVE, Traffic())
    with pytest.raises(ValueError, match="finite"):
        rainflow_life(np.array([1.0, np.nan]), S_B, CURVE, Traffic())
    with pytest.raises(ValueError, match="1-D"):
        rainflow_life(np.zeros((3, 3)), S_B, CURVE, Traffic())
    with pytest.raises(ValueError, match="traffic.trains_per_hour"):
        rainflow_life(np.zeros(3), S_B, CURVE, Traffic(trains_per_hour=0.0))
