"""Bad clip input is refused with a message naming the field, the value and what is allowed,
before any meshing or solving."""

import dataclasses
import math
import time

import pytest

from vtts.clip.geometry import ClipGeometry
from vtts.clip.unit import unit_solution
from vtts.errors import ScenarioError


def _refused(tmp_path, match, **changes):
    g = dataclasses.replace(ClipGeometry(), **changes)
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError, match=match) as err:
        unit_solution(g, 206e9, 0.29, directory=tmp_path)
    assert time.perf_counter() - t0 < 1.0  # refused before any FE work
    assert not list(tmp_path.iterdir())
    return err.value


def test_bar_diameter_not_positive_is_refused(tmp_path):
    e = _refused(tmp_path, r"clip\.geometry\.bar_diameter = 0\.0 .*> 0", bar_diameter=0.0)
    assert e.field == "clip.geometry.bar_diameter"
    _refused(tmp_path, "bar_diameter", bar_diameter=-0.02)


def test_bar_diameter_larger_than_a_bend_radius_is_refused(tmp_path):
    e = _refused(tmp_path, r"rear_arch_radius .*bar diameter", bar_diameter=0.030)
    assert e.field == "clip.geometry.rear_arch_radius"
    _refused(tmp_path, r"toe_bend_radius", toe_bend_radius=0.015)


def test_mesh_too_coarse_for_the_bar_is_refused(tmp_path):
    e = _refused(tmp_path, r"mesh_size = 0\.012 .*too coarse", mesh_size=0.012)
    assert e.field == "clip.geometry.mesh_size"


def test_mesh_too_fine_for_this_machine_is_refused(tmp_path):
    _refused(tmp_path, r"mesh_size .*DOFs", mesh_size=0.001)


def test_overlapping_bends_are_refused_with_the_geometry_named(tmp_path):
    _refused(tmp_path, r"clip\.geometry .*bends overlap", toe_bend_radius=0.06)


def test_non_finite_and_out_of_range_fields_are_refused(tmp_path):
    _refused(tmp_path, "leg_length .*finite", leg_length=math.nan)
    _refused(tmp_path, "front_arch_angle", front_arch_angle=math.radians(170))
    _refused(tmp_path, "hole_length", hole_length=0.2)


def test_bad_material_is_refused(tmp_path):
    with pytest.raises(ScenarioError, match="material.poisson_ratio"):
        unit_solution(ClipGeometry(), 206e9, 0.5, directory=tmp_path)
    with pytest.raises(ScenarioError, match="material.youngs_modulus"):
        unit_solution(ClipGeometry(), -1.0, 0.29, directory=tmp_path)
