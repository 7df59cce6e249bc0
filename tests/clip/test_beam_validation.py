"""The Q2-hexahedron solid model against beam theory: straight cantilever and quarter ring.

Both bars are round (d = 20 mm, like the clip), clamped at the root face (every
displacement component zero) and loaded at the free end face by a prescribed
deflection through a tilt-free rigid patch (force, no moment), so the FE reaction
is the tip force of a point load.
"""

import math

import numpy as np
import pytest

from vtts.clip.centreline import rounded_polyline
from vtts.clip.fe import Fixed, Q2Basis, RigidPatch, solve_unit, stiffness_matrix
from vtts.clip.mesh import axial_stations, section_counts, sweep
from vtts.clip.stress import nodal_stress

E, NU = 206e9, 0.29
D = 0.020
G = E / (2 * (1 + NU))
AREA = math.pi * D**2 / 4
I = math.pi * D**4 / 64
J = 2 * I
W = math.pi * D**3 / 32  # section modulus, m³
KAPPA = 6 * (1 + NU) / (7 + 6 * NU)  # Timoshenko shear coefficient of a circle (Cowper 1966)


def _solve(vertices, radii, mesh_size, direction):
    names = [("bar", "bar")] * (len(vertices) - 1)
    cl = rounded_polyline(
        np.array(vertices), radii, names, [("bend", "bar")] * len(radii), (0, 1, 0)
    )
    mesh = sweep(cl, D / 2, axial_stations(cl, mesh_size, []), *section_counts(D, mesh_size))
    basis = Q2Basis.from_mesh(mesh.skfem())
    K = stiffness_matrix(basis, E, NU)
    root = np.where(mesh.s < 1e-12)[0]
    tip = np.where(mesh.s > cl.length - 1e-12)[0]
    cons = [Fixed(root, (0, 1, 2)), RigidPatch(tip, np.array(direction, float), prescribed=True)]
    sol = solve_unit(K, mesh.points, cons, mesh.band_key, deflection=1e-3)
    return cl, mesh, basis, sol


@pytest.mark.parametrize("mesh_size", [0.008, 0.005])
def test_straight_round_cantilever_tip_deflection_vs_beam_theory(mesh_size):
    """Cantilever of length L = 0.2 m under a tip deflection δ (Timoshenko beam theory).

    Tip force ``P = δ / (L³/(3EI) + L/(κGA))``; root bending stress ``σ = P L / W``
    (Gere & Timoshenko, Mechanics of Materials, §9). The FE root stress is the
    surface ``σ_x`` extrapolated linearly to the root from 1–3 bar diameters away
    (the clamped face itself is a stress singularity, St-Venant). Both within 2 %.
    """
    L = 0.2
    _, mesh, basis, sol = _solve([[0, 0, 0], [L, 0, 0]], [], mesh_size, [0, 0, 1])
    P_beam = 1e-3 / (L**3 / (3 * E * I) + L / (KAPPA * G * AREA))
    P_fe = sol.reaction * 1e-3
    assert P_fe == pytest.approx(P_beam, rel=0.02)

    sigma = nodal_stress(basis, sol.u, E, NU)
    xs = np.unique(mesh.s[(mesh.s >= D - 1e-9) & (mesh.s <= 3 * D + 1e-9)])
    top = [sigma[(np.abs(mesh.s - x) < 1e-12) & mesh.on_surface, 0].max() for x in xs]
    slope, root = np.polyfit(xs, top, 1)
    assert root == pytest.approx(P_fe * L / W, rel=0.02)
    assert slope == pytest.approx(-P_fe / W, rel=0.02)  # σ = P (L - x) / W


def test_curved_round_bar_quarter_ring_vs_castigliano():
    """Quarter ring of radius R = 0.1 m (R/d = 5), clamped at one end, loaded at the
    other perpendicular to its plane: bending ``M = P R sin φ`` and torsion
    ``T = P R (1 - cos φ)`` (φ from the load point), so by Castigliano

        δ / P = R³ [π / (4 EI) + (3π/4 - 2) / (GJ)] + (π R / 2) / (κ G A)

    (Roark's Formulas for Stress and Strain, 7th ed., Table 9.3 case 1 family).
    The FE tip force is within 2 %.
    """
    R = 0.1
    _, _, _, sol = _solve([[0, 0, 0], [R, 0, 0], [R, R, 0]], [R], 0.008, [0, 0, 1])
    flexibility = R**3 * (math.pi / (4 * E * I) + (3 * math.pi / 4 - 2) / (G * J))
    flexibility += (math.pi * R / 2) / (KAPPA * G * AREA)
    assert sol.reaction == pytest.approx(1 / flexibility, rel=0.02)


def test_curved_round_bar_quarter_ring_in_plane_vs_castigliano():
    """Same quarter ring, end load along x in its plane: Castigliano with bending,
    normal force and shear, ``δ/P = ∫ (M²/EI + N²/EA + V²/κGA) R dθ`` with
    ``M = P R cos θ``, ``N = P cos θ``, ``V = P sin θ`` (θ from the root). Within 2 %.
    """
    R = 0.1
    _, _, _, sol = _solve([[0, 0, 0], [R, 0, 0], [R, R, 0]], [R], 0.008, [1, 0, 0])
    th = np.linspace(0.0, math.pi / 2, 20001)
    integrand = (R * np.cos(th)) ** 2 / (E * I) + np.cos(th) ** 2 / (E * AREA)
    integrand += np.sin(th) ** 2 / (KAPPA * G * AREA)
    flexibility = np.trapezoid(integrand, th) * R
    assert sol.reaction == pytest.approx(1 / flexibility, rel=0.02)


def test_quarter_ring_stiffness_is_mesh_independent():
    """Q2 bars are converged already at 8 elements round the section: the quarter-ring
    stiffness at h = 10, 6.7 and 5 mm agrees within 0.1 % (measured spread 0.08 %; the
    rest of the gap to Castigliano is the clamped root and thin-ring theory)."""
    R = 0.1
    k = [_solve([[0, 0, 0], [R, 0, 0], [R, R, 0]], [R], h, [0, 0, 1])[3].reaction
         for h in (0.010, 0.0067, 0.005)]  # fmt: skip
    assert (max(k) - min(k)) / min(k) < 1e-3
