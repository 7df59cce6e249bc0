"""Centreline construction and the swept Q2 mesh: geometry invariants."""

import math

import numpy as np
import pytest

from vtts.clip.centreline import rounded_polyline
from vtts.clip.fe import Q2Basis
from vtts.clip.geometry import ClipGeometry
from vtts.clip.mesh import axial_stations, section_counts, sweep
from vtts.clip.section import o_grid


def _quarter_ring(R=0.1):
    names = [("a", "a"), ("b", "b")]
    return rounded_polyline(np.array([[0, 0, 0], [R, 0, 0], [R, R, 0]]), [R], names,
                            [("ring", "ring")], (0, 1, 0))  # fmt: skip


def test_rounded_corner_is_a_tangent_arc():
    """A 90° corner of radius R: arc length R π/2, tangent turns continuously from +x to +y."""
    R = 0.1
    cl = _quarter_ring(R)
    assert cl.length == pytest.approx(R * math.pi / 2, rel=1e-12)
    s = np.linspace(0, cl.length, 101)
    C, t, e1, e2 = cl.evaluate(s)
    assert np.allclose(np.linalg.norm(C - [0, R, 0], axis=1), R)  # centre at (0, R, 0)
    assert np.allclose(t[0], [1, 0, 0]) and np.allclose(t[-1], [0, 1, 0])
    assert np.allclose(np.einsum("ij,ij->i", t, e1), 0) and np.allclose(
        np.linalg.norm(e1, axis=1), 1
    )
    assert np.allclose(np.cross(e1, e2), t)  # right-handed frame t = e1 × e2


def test_rotation_minimising_frame_has_no_twist_on_a_planar_bend():
    """In a planar bend the RMF axis normal to the plane stays normal to it (no twist)."""
    cl = _quarter_ring()
    _, _, e1, e2 = cl.evaluate(np.linspace(0, cl.length, 11))
    # e1 starts in-plane (+y), so e2 = t × ... stays along ±z throughout
    assert np.allclose(np.abs(e2[:, 2]), 1.0)


def test_overlapping_bends_are_refused():
    V = np.array([[0, 0, 0], [0.01, 0, 0], [0.01, 0.01, 0], [0, 0.01, 0]])
    names = [("s", "s")] * 3
    with pytest.raises(ValueError, match="overlap"):
        rounded_polyline(V, [0.02, 0.02], names, [("b", "b")] * 2, (0, 1, 0))


@pytest.mark.parametrize("n_core, n_ring", [(2, 1), (3, 1), (4, 2)])
def test_section_nodes_on_the_circle_and_cells_counter_clockwise(n_core, n_ring):
    r = 0.01
    sec = o_grid(r, n_core, n_ring)
    assert np.allclose(np.linalg.norm(sec.points[sec.on_surface], axis=1), r)
    assert sec.on_surface.sum() == 8 * n_core
    P = sec.points
    for c in sec.cells:  # signed area of the corner quadrilateral
        q = P[[c[0, 0], c[2, 0], c[2, 2], c[0, 2]]]
        area = 0.5 * np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1])
        assert area > 0


@pytest.mark.parametrize("mesh_size", [0.010, 0.006])
def test_volume_of_swept_quarter_ring_equals_pappus(mesh_size):
    """Q2 isoparametric volume of a bent round bar = π r² × centreline length (Pappus)."""
    cl = _quarter_ring()
    r = 0.01
    mesh = sweep(cl, r, axial_stations(cl, mesh_size, []), *section_counts(2 * r, mesh_size))
    basis = Q2Basis.from_mesh(mesh.skfem())
    assert basis.dx.sum() == pytest.approx(math.pi * r**2 * cl.length, rel=2e-3)
    assert (basis.dx > 0).all()


def test_mesh_nodes_follow_the_swept_geometry():
    """Every node sits at C(s) + a e1 + b e2; surface nodes at the bar radius."""
    g = ClipGeometry(mesh_size=0.010)
    cl = g.centreline()
    mesh = sweep(cl, g.bar_radius, axial_stations(cl, g.mesh_size, []), 2, 1)
    C, _, e1, e2 = cl.evaluate(mesh.s)
    X = C + mesh.ab[:, :1] * e1 + mesh.ab[:, 1:] * e2
    assert np.allclose(X, mesh.points, atol=1e-12)
    assert np.allclose(np.linalg.norm(mesh.ab[mesh.on_surface], axis=1), g.bar_radius)
    # the scikit-fem mesh built from it has the same node numbering
    assert np.allclose(mesh.skfem().doflocs.T, mesh.points)


def test_axial_stations_contain_piece_ends_and_breakpoints():
    g = ClipGeometry()
    cl = g.centreline()
    st = axial_stations(cl, 0.007, [0.0123])
    for p in cl.pieces:
        assert np.min(np.abs(st - p.s0)) < 1e-12
    assert np.min(np.abs(st - 0.0123)) < 1e-12
    assert np.max(np.diff(st)) <= 0.007 + 1e-12
