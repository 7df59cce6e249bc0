"""Assembled vehicle matrices against the hand-written equations of the half car.

Sign convention: z down, a point at offset a (ahead > 0) moves Z − aβ; air spring
1 joins the carbody at +lc to bogie 1, axle box j joins bogie at ±lt to wheelset j
(Zhai, Vehicle–Track Coupled Dynamics, 2020, §2.2, rewritten in this convention).
"""

import numpy as np

from vtts.scenario import Vehicle
from vtts.vehicle import assemble_vehicle, wheel_offsets


def hand_written(v: Vehicle):
    ks, kp = v.secondary_stiffness, v.primary_stiffness
    lc, lt = v.half_bogie_spacing, v.half_wheelbase
    K = np.zeros((10, 10))
    # carbody bounce: Mc Z̈c + 2Ksz Zc − Ksz (Zt1 + Zt2) = Mc g
    K[0, [0, 2, 4]] = [2 * ks, -ks, -ks]
    # carbody pitch: Jc β̈c + 2Ksz lc² βc + Ksz lc (Zt1 − Zt2)
    K[1, [1, 2, 4]] = [2 * ks * lc**2, ks * lc, -ks * lc]
    for zt, bt, sgn, w1, w2 in ((2, 3, +1, 6, 7), (4, 5, -1, 8, 9)):
        # bogie bounce: Mt Z̈t + (2Kpz + Ksz) Zt − Ksz (Zc ∓ lc βc) − Kpz (Zw1 + Zw2)
        K[zt, [0, 1, zt, w1, w2]] = [-ks, sgn * ks * lc, 2 * kp + ks, -kp, -kp]
        # bogie pitch: Jt β̈t + 2Kpz lt² βt + Kpz lt (Zw1 − Zw2)
        K[bt, [bt, w1, w2]] = [2 * kp * lt**2, kp * lt, -kp * lt]
        # wheelsets: Mw Z̈w + Kpz Zw − Kpz (Zt ∓ lt βt) = Mw g − P
        K[w1, [zt, bt, w1]] = [-kp, kp * lt, kp]
        K[w2, [zt, bt, w2]] = [-kp, -kp * lt, kp]
    return K


def test_assembled_stiffness_equals_hand_written_equations():
    v = Vehicle()
    K_hand = hand_written(v)
    vm = assemble_vehicle(v)
    np.testing.assert_allclose(vm.K, K_hand, rtol=1e-12, atol=1e-6)


def test_assembled_damping_equals_hand_written_equations():
    """C has the pattern of K with Csz, Cpz in place of Ksz, Kpz."""
    v = Vehicle()
    damped = Vehicle(secondary_stiffness=v.secondary_damping, primary_stiffness=v.primary_damping)
    K_as_C = hand_written(damped)
    np.testing.assert_allclose(assemble_vehicle(v).C, K_as_C, rtol=1e-12, atol=1e-9)


def test_matrices_symmetric_and_mass_halved():
    v = Vehicle()
    vm = assemble_vehicle(v)
    np.testing.assert_allclose(vm.K, vm.K.T)
    np.testing.assert_allclose(vm.C, vm.C.T)
    assert vm.M[0] == v.carbody_mass / 2 and vm.M[6] == v.wheelset_mass / 2
    # rigid bounce of the whole car stretches no spring; so does a rigid pitch
    bounce = np.array([1, 0, 1, 0, 1, 0, 1, 1, 1, 1.0])
    offsets = wheel_offsets(v)
    pitch = np.array([0, 1, -v.half_bogie_spacing, 1, v.half_bogie_spacing, 1, *(-offsets)])
    np.testing.assert_allclose(vm.K @ bounce, 0, atol=1e-6)
    np.testing.assert_allclose(vm.K @ pitch, 0, atol=1e-4)


def test_gravity_balances_static_wheel_load():
    """Σ Fg = (Mc + 2Mt + 4Mw) g / 2 on one rail: four wheels of (Mc+2Mt+4Mw) g / 8."""
    v = Vehicle()
    vm = assemble_vehicle(v)
    assert np.isclose(vm.Fg.sum() / 4, v.static_wheel_load)
    assert np.isclose(v.static_wheel_load, 74_065.5)
