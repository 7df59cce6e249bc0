"""Shared fixtures of the clip tests: a coarse clip, solved once per session into a tmp cache."""

import pytest

from vtts.clip.geometry import ClipGeometry
from vtts.clip.unit import unit_solution
from vtts.scenario import Material

COARSE_MESH = 0.010  # m: 8 quadratic elements round the bar, ~1-2 s per solve


@pytest.fixture(scope="session")
def clip_cache(tmp_path_factory):
    """A unit-solution cache directory private to this test session."""
    return tmp_path_factory.getbasetemp() / "vtts-clip-cache"


@pytest.fixture(scope="session")
def coarse_geometry():
    return ClipGeometry(mesh_size=COARSE_MESH)


@pytest.fixture(scope="session")
def coarse_unit(coarse_geometry, clip_cache):
    m = Material()
    return unit_solution(coarse_geometry, m.youngs_modulus, m.poisson_ratio, directory=clip_cache)
