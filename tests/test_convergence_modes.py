"""Convergence of the paper case in the number of rail modes NM and slab modes NS.

Defaults chosen from these runs (README, "Mode convergence"): NM = L/a (250 for
150 m at 0.6 m), NS = 16. The densest stable rail basis at Δt = 1e-4 s is
NM ≈ 1.36 L/a (340): beyond it ωmax Δt > 2.
"""

import numpy as np
import pytest

from vtts import Scenario
from vtts.global_model import run_global

KEYS = (
    "max_wheel_rail_force_kn",
    "fastener_force_amplitude_kn_FR1",
    "fastener_tension_max_kn_FL1",
    "clip_displacement_amplitude_mm_FR1",
)


@pytest.fixture(scope="module")
def paper_default():
    return run_global(Scenario()).summary()


def _rel(a, b):
    return np.array([abs(a[k] / b[k] - 1) for k in KEYS])


def test_rail_modes_default_within_one_percent_of_densest_stable_basis(paper_default):
    dense = run_global(Scenario().replace(**{"rail.n_modes": 340})).summary()
    coarse = run_global(Scenario().replace(**{"rail.n_modes": 150})).summary()
    assert np.all(_rel(paper_default, dense) < 0.012)
    # the wheel–rail force converges from below as modes are added
    assert coarse[KEYS[0]] < paper_default[KEYS[0]] <= dense[KEYS[0]] * (1 + 1e-4)


def test_slab_modes_differences_shrink(paper_default):
    """NS = 4, 8, 16 (default), 24: successive changes shrink; 16 is within 0.5 % of 24."""
    runs = {
        ns: run_global(Scenario().replace(**{"slab.n_elastic_modes": ns})).summary()
        for ns in (4, 8, 24)
    }
    runs[16] = paper_default
    d1 = _rel(runs[4], runs[8]).max()
    d2 = _rel(runs[8], runs[16]).max()
    d3 = _rel(runs[16], runs[24]).max()
    assert d1 > d2 > d3
    assert d3 < 0.005
