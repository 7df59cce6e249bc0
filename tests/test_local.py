"""vtts.run_local: hot-spot stress histories from clip displacements (spec §2).

A coarse clip mesh (10 mm) keeps these logic tests fast; the unit solution is
solved once into a cache shared by the session.
"""

import types
import warnings

import meshio
import numpy as np
import pandas as pd
import pytest

from vtts.local import LocalResult, fe_unit_solution, run_local, with_fe_toe_stiffness
from vtts.scenario import Scenario


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.getbasetemp() / "vtts-clip-cache"


@pytest.fixture(scope="module")
def scenario():
    return Scenario().replace(**{"clip.geometry.mesh_size": 0.010})


@pytest.fixture(scope="module")
def unit(scenario, cache):
    return fe_unit_solution(scenario, cache)


def _global(d: dict, t=None):
    t = np.linspace(0.0, 0.1, len(next(iter(d.values())))) if t is None else t
    return types.SimpleNamespace(clip_displacement=pd.DataFrame(d, index=pd.Index(t, name="t")))


def _fe_scenario(scenario, unit):
    return scenario.replace(**{"clip.toe_stiffness": unit.toe_stiffness})


def test_stress_is_unit_stress_times_toe_deflection(scenario, unit, cache):
    """σ_hot(t) = vm_unit · (F_clamp / k_toe − d(t)); rail pressed down unloads the toe."""
    sc = _fe_scenario(scenario, unit)
    d = {"FL1": [0.0, -0.5e-3, 0.3e-3], "FR1": [0.0, 1e-3, -2e-3]}
    res = run_local(sc, _global(d), cache_dir=cache)
    k, F = unit.toe_stiffness, sc.clip.clamping_force
    vm = res.hot_spot.von_mises_unit
    for label, hist in d.items():
        expected = vm * (F / k - np.asarray(hist))
        assert np.allclose(res.stress_history[label].to_numpy(), expected, rtol=1e-12)
    assert res.installed_stress == pytest.approx(vm * F / k)
    assert res.worst_clip == "FR1"  # the largest uplift (d = -2 mm) loads the toe most
    assert res.max_stress["FR1"] == pytest.approx(vm * (F / k + 2e-3))
    assert res.min_stress["FR1"] == pytest.approx(vm * (F / k - 1e-3))
    assert res.summary.loc["FR1", "time_of_max_s"] == pytest.approx(0.1)
    assert res.warnings == ()
    assert isinstance(res, LocalResult)


def test_linearity_twice_the_toe_deflection_twice_the_stress(scenario, unit, cache):
    """With d chosen so that δtoe doubles, the hot-spot stress doubles."""
    sc = _fe_scenario(scenario, unit)
    d0 = sc.clip.clamping_force / unit.toe_stiffness
    d = {"FR1": [0.0, -d0]}  # δtoe = d0, then 2 d0
    s = run_local(sc, _global(d), cache_dir=cache).stress_history["FR1"].to_numpy()
    assert s[1] == pytest.approx(2 * s[0], rel=1e-12)


def test_toe_lift_off_gives_zero_stress_and_a_warning(scenario, unit, cache):
    """δtoe <= 0 (rail pushed down by more than δ0): the toe leaves the insulator."""
    sc = _fe_scenario(scenario, unit)
    d0 = sc.clip.clamping_force / unit.toe_stiffness
    with pytest.warns(UserWarning, match="lifts off"):
        res = run_local(sc, _global({"FR2": [0.0, 1.5 * d0, d0]}), cache_dir=cache)
    s = res.stress_history["FR2"].to_numpy()
    assert s[1] == 0.0 and s[2] == 0.0 and s[0] > 0
    assert res.summary.loc["FR2", "lift_off_samples"] == 2
    assert res.toe_deflection["FR2"].iloc[1] == pytest.approx(-0.5 * d0)
    assert any("lifts off" in w for w in res.warnings)


def test_toe_stiffness_mismatch_warns_and_write_back_silences_it(scenario, unit, cache):
    sc = scenario.replace(**{"clip.toe_stiffness": 0.5 * unit.toe_stiffness})
    with pytest.warns(UserWarning, match="differs by"):
        res = run_local(sc, _global({"FR1": [0.0, 1e-4]}), cache_dir=cache)
    assert res.toe_stiffness_mismatch == pytest.approx(1.0)
    assert "kN/mm" in res.warnings[0]
    back = res.with_fe_toe_stiffness(sc)
    assert back.clip.toe_stiffness == unit.toe_stiffness
    assert with_fe_toe_stiffness(sc, cache).clip.toe_stiffness == unit.toe_stiffness
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert run_local(back, _global({"FR1": [0.0, 1e-4]}), cache_dir=cache).warnings == ()


def test_unknown_fastener_label_is_refused(scenario, cache):
    g = _global({"FL1": [0.0, 1e-4], "FR1": [0.0, 2e-4]})
    with pytest.raises(ValueError, match=r"unknown fastener label 'FR7'.*FL1, FR1"):
        run_local(scenario, g, fasteners=["FR7"], cache_dir=cache)
    with pytest.raises(ValueError, match="not a fastener label"):
        run_local(scenario, _global({"X3": [0.0, 1e-4]}), cache_dir=cache)


def test_subset_of_fasteners(scenario, unit, cache):
    sc = _fe_scenario(scenario, unit)
    g = _global({"FL1": [0.0, 1e-4], "FR1": [0.0, 2e-4]})
    res = run_local(sc, g, fasteners="FL1", cache_dir=cache)
    assert list(res.stress_history.columns) == ["FL1"]


def test_bad_clamping_force_refused_before_fe_work(scenario, tmp_path):
    for bad in (0.0, -5e3):
        sc = scenario.replace(**{"clip.clamping_force": bad})
        with pytest.raises(Exception, match=r"clip\.clamping_force") as err:
            run_local(sc, _global({"FR1": [0.0]}), cache_dir=tmp_path)
        assert "> 0 N" in str(err.value)
    assert not list(tmp_path.iterdir())  # nothing solved or cached


def test_write_outputs(scenario, unit, cache, tmp_path):
    sc = _fe_scenario(scenario, unit)
    g = _global({"FL1": [0.0, 0.5e-3, -0.2e-3], "FR1": [0.0, -1e-3, 0.4e-3]})
    res = run_local(sc, g, cache_dir=cache)
    paths = res.write(tmp_path)
    csv = pd.read_csv(paths["hot_spot_stress"], index_col="time_s")
    assert np.allclose(csv.to_numpy(), res.stress_history.to_numpy())
    vtu = meshio.read(paths["vtu"])
    t_peak = res.summary.loc["FR1", "time_of_max_s"]
    delta = res.toe_deflection.loc[t_peak, "FR1"]
    assert np.max(vtu.point_data["von_mises"][unit.searchable]) == pytest.approx(
        unit.von_mises[unit.searchable].max() * delta, rel=1e-9
    )
    assert paths["png"].stat().st_size > 10_000
    assert pd.read_csv(paths["clips"], index_col="fastener").loc["FR1", "max_stress_pa"] > 0
