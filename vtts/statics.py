"""Static equilibrium of vehicle + track under gravity at the start position (spec §1.5).

The half car on two air springs and four axle boxes is statically determinate,
but the solve below does not rely on it: it iterates

1. track under the wheel loads P (linear solve in modal coordinates),
2. wheel displacement Zw = Zr(xw) + Z0(xw) + G P^(2/3) (Hertz, spec §1.3),
3. carbody and bogies from K_bb Xb = Fg_b − K_bw Zw, and the wheel loads from
   the wheelset rows, P = Fg_w − (K Xv)_w,

until P stops changing. Preloaded rail seats iterate their regime (pad
compressed or separated) as an active set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtts.contact import hertz_compression
from vtts.model import Model, track_stiffness

__all__ = ["StaticState", "static_equilibrium"]


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium.

    Attributes
    ----------
    vehicle : ndarray, shape (10,)
        Vehicle DOFs, m and rad.
    rail : ndarray, shape (NM,)
        Rail modal coordinates qk, sqrt(kg)·m.
    slab : ndarray, shape (n_slabs · NS2,)
        Slab modal coordinates Tn, m.
    wheel_force : ndarray, shape (4,)
        Static wheel–rail forces, N.
    """

    vehicle: np.ndarray
    rail: np.ndarray
    slab: np.ndarray
    wheel_force: np.ndarray


def _track_under_loads(model: Model, P: np.ndarray, s_wheels: np.ndarray):
    sc = model.scenario
    kf = model.layout.stiffness
    preloaded = sc.fastener.seat == "preloaded"
    k2 = 2 * sc.clip.toe_stiffness
    Pc = 2 * sc.clip.clamping_force
    separated = np.zeros(model.layout.n_fasteners, bool)
    Yw = model.wheel_shapes(s_wheels)
    f = np.zeros(model.n_modes + model.n_slab_modes * model.layout.n_slabs)
    f[: model.n_modes] = Yw.T @ P
    for _ in range(50):
        seat = kf + k2 if preloaded else kf.copy()
        seat[separated] = k2  # clips only: F = −Pc + 2 k_toe d
        K, D = track_stiffness(model, seat)
        rhs = f.copy()
        if separated.any():
            rhs += D[separated].T @ np.full(separated.sum(), Pc)  # move −Pc to the right
        u = np.linalg.solve(K, rhs)
        if not preloaded:
            return u, Yw
        d = D @ u
        new = d < -Pc / kf
        if np.array_equal(new, separated):
            return u, Yw
        separated = new
    raise RuntimeError("static rail-seat regimes did not settle in 50 iterations")


def static_equilibrium(model: Model, z0_wheels: np.ndarray, tol: float = 1e-9) -> StaticState:
    """Solve the nonlinear static problem at t = 0.

    Parameters
    ----------
    model : Model
    z0_wheels : ndarray, shape (4,)
        Irregularity under each wheel at t = 0, m (positive = dip).
    tol : float
        Relative change of P that ends the iteration, –.
    """
    veh = model.vehicle
    K, Fg = veh.K, veh.Fg
    body, wheels = np.arange(6), np.arange(6, 10)
    P = np.full(4, Fg.sum() / 4)
    nm = model.n_modes
    for _ in range(100):
        u, Yw = _track_under_loads(model, P, model.wheel_s0)
        zr_w = Yw @ u[:nm]
        Zw = zr_w + z0_wheels + hertz_compression(P, model.contact_G)
        Xb = np.linalg.solve(K[np.ix_(body, body)], Fg[body] - K[np.ix_(body, wheels)] @ Zw)
        Xv = np.concatenate([Xb, Zw])
        P_new = Fg[wheels] - (K @ Xv)[wheels]
        done = np.max(np.abs(P_new - P)) <= tol * np.max(np.abs(P))
        P = P_new
        if done:
            break
    u, Yw = _track_under_loads(model, P, model.wheel_s0)
    zr_w = Yw @ u[:nm]
    Zw = zr_w + z0_wheels + hertz_compression(P, model.contact_G)
    Xb = np.linalg.solve(K[np.ix_(body, body)], Fg[body] - K[np.ix_(body, wheels)] @ Zw)
    return StaticState(vehicle=np.concatenate([Xb, Zw]), rail=u[:nm], slab=u[nm:], wheel_force=P)
