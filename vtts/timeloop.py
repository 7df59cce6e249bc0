"""The compiled time loop: Zhai's explicit scheme over the coupled vehicle–track model.

Free of I/O. Per step the rail ↔ fastener coupling costs three discrete sine
transforms (rail displacement and velocity at the fasteners, generalised
fastener forces; :mod:`vtts.rail_transform`) instead of dense N × NM products.
Mode shapes at the moving wheels come from the angle-addition recurrence for
sin(kθ), not from NM sine calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vtts.rail_transform import fasteners_to_modal, modal_to_fasteners

__all__ = ["run_loop"]


@njit(cache=True, fastmath={"reassoc", "contract", "nsz"})
def _accelerations(
    t, Xv, Vv, q, qd, T, Td, z0, Av, qa, Ta, P, Frec_all, d_all, zb_all,
    M, C, K, Fg, omega2, crail, perm, amp, theta_scale, wheel_s0, speed,
    kf, cf, preloaded, Pc, k2, slab_of, Xf, Ms, Om2, cslab, Kiso, Ciso, G,
    gen, sgen, Yw_s, forces, work, zr_run, vr_run, F_run, wheel_work,
):  # fmt: skip
    N = perm.shape[0]
    NM = q.shape[0]
    ns2 = Om2.shape[1]
    n_slabs = Kiso.shape[0]
    for k in range(sgen.shape[0]):
        sgen[k] = 0.0
    modal_to_fasteners(q, amp, work, zr_run)  # Zr at the fasteners (running order)
    modal_to_fasteners(qd, amp, work, vr_run)  # Żr
    # fasteners: F = kf (Zr − Zb) + cf (Żr − Żb), compression positive (spec §1.2)
    for i in range(N):
        zr = zr_run[perm[i]]
        vr = vr_run[perm[i]]
        zb = 0.0
        vb = 0.0
        sl = slab_of[i]
        if sl >= 0:
            for m in range(ns2):
                zb += Xf[i, m] * T[sl * ns2 + m]
                vb += Xf[i, m] * Td[sl * ns2 + m]
        d = zr - zb
        dd = vr - vb
        if preloaded and kf[i] * d < -Pc:
            F = -Pc + k2 * d  # pad separated: clips only
        elif preloaded:
            F = (kf[i] + k2) * d + cf[i] * dd  # pad + clips in parallel
        else:
            F = kf[i] * d + cf[i] * dd
        Frec_all[i] = F
        d_all[i] = d
        zb_all[i] = zb
        F_run[perm[i]] = -F  # the fasteners push the rail up
        if sl >= 0:
            for m in range(ns2):
                sgen[sl * ns2 + m] += F * Xf[i, m]
    fasteners_to_modal(F_run, amp, gen)  # −Σ Fi Yk(xi)
    # wheels: Yk(s) = amp sin(kθ), θ = π s / L, by angle addition; the four
    # wheels' recurrences are interleaved (independent chains run in parallel)
    s0, c0, s1, c1, zw = wheel_work[0], wheel_work[1], wheel_work[2], wheel_work[3], wheel_work[4]
    for j in range(4):
        zw[j] = 0.0
        th = theta_scale * (wheel_s0[j] + speed * t)
        s1[j] = np.sin(th)
        c1[j] = np.cos(th)
        s0[j] = s1[j]
        c0[j] = c1[j]
    for k in range(NM):
        for j in range(4):
            y = amp * s0[j]
            Yw_s[j, k] = y
            zw[j] += y * q[k]
            s0[j], c0[j] = s0[j] * c1[j] + c0[j] * s1[j], c0[j] * c1[j] - s0[j] * s1[j]
    for j in range(4):
        delta = Xv[6 + j] - zw[j] - z0[j]  # δ = Zw − Zr(xw) − Z0(xw) (spec §1.3)
        if forces.shape[0]:
            P[j] = forces[j]  # prescribed moving forces (validation against Frýba)
        elif delta > 0.0:
            P[j] = (delta / G) ** 1.5
        else:
            P[j] = 0.0
    for k in range(NM):
        gen[k] += P[0] * Yw_s[0, k] + P[1] * Yw_s[1, k] + P[2] * Yw_s[2, k] + P[3] * Yw_s[3, k]
    # rail modes: q̈k = −ωk² qk − 2ζωk q̇k − Σ Fi Yk(xi) + Σ Pj Yk(xwj)
    for k in range(NM):
        qa[k] = gen[k] - omega2[k] * q[k] - crail[k] * qd[k]
    # slabs: Ms (T̈ + Ω² T) = Σ Fi X(xi) − Σ (ks Zs + cs Żs) X(xj)
    for sl in range(n_slabs):
        o = sl * ns2
        for m in range(ns2):
            f = sgen[o + m]
            for n in range(ns2):
                f -= Kiso[sl, m, n] * T[o + n] + Ciso[sl, m, n] * Td[o + n]
            Ta[o + m] = f / Ms[sl] - Om2[sl, m] * T[o + m] - cslab[sl, m] * Td[o + m]
    # vehicle: M Ẍv = Fg − C Ẋv − K Xv − Bᵀ P
    for a in range(10):
        f = Fg[a]
        for b in range(10):
            f -= C[a, b] * Vv[b] + K[a, b] * Xv[b]
        if a >= 6:
            f -= P[a - 6]
        Av[a] = f / M[a]


@njit(cache=True)
def _zhai(x, v, a, a_prev, dt, psi, phi):
    """Zhai update in place (spec §1.5).

    X(n+1) = Xn + Ẋn Δt + (½+ψ) Ẍn Δt² − ψ Ẍ(n−1) Δt²
    Ẋ(n+1) = Ẋn + (1+φ) Ẍn Δt − φ Ẍ(n−1) Δt
    """
    for i in range(x.shape[0]):
        x[i] += v[i] * dt + ((0.5 + psi) * a[i] - psi * a_prev[i]) * dt * dt
        v[i] += ((1.0 + phi) * a[i] - phi * a_prev[i]) * dt
        a_prev[i] = a[i]


@njit(cache=True)
def run_loop(
    dt, psi, phi, n_steps, decimation,
    M, C, K, Fg, omega2, crail, perm, amp, theta_scale, wheel_s0, speed,
    kf, cf, preloaded, Pc, k2, slab_of, Xf, Ms, Om2, cslab, Kiso, Ciso, G, z0,
    Xv, q, T, Vv, qd, Td, rec, forces,
    out_P, out_F, out_d, out_zr, out_zb, out_Xv, Fmax, Fmin, dmax, dmin, loss_steps,
):  # fmt: skip
    """Integrate ``n_steps`` steps from the state ``Xv, q, T`` / ``Vv, qd, Td`` (updated in place).

    ``forces`` is empty for Hertz contact, or the four wheel forces (N) to
    apply as constant moving loads instead (used to validate the rail against
    Frýba's closed form). Returns ``(status, dof)``: status 0 = done; k > 0 =
    non-finite or runaway state found at step k − 1, ``dof`` the index into
    [vehicle, rail, slab] that went bad.
    """
    N = perm.shape[0]
    NM = q.shape[0]
    nsd = T.shape[0]
    Av = np.zeros(10)
    qa = np.zeros(NM)
    Ta = np.zeros(nsd)
    Av0 = np.zeros(10)
    qa0 = np.zeros(NM)
    Ta0 = np.zeros(nsd)
    P = np.zeros(4)
    F_all = np.zeros(N)
    d_all = np.zeros(N)
    zb_all = np.zeros(N)
    gen = np.zeros(NM)
    sgen = np.zeros(nsd)
    Yw_s = np.zeros((4, NM))
    work = np.zeros(N)
    zr_run = np.zeros(N)
    vr_run = np.zeros(N)
    F_run = np.zeros(N)
    wheel_work = np.zeros((5, 4))
    n_rec = rec.shape[0]
    for step in range(n_steps + 1):
        if step > 0:
            p = psi if step > 1 else 0.0
            f = phi if step > 1 else 0.0
            _zhai(Xv, Vv, Av, Av0, dt, p, f)
            _zhai(q, qd, qa, qa0, dt, p, f)
            _zhai(T, Td, Ta, Ta0, dt, p, f)
        _accelerations(
            step * dt, Xv, Vv, q, qd, T, Td, z0[step], Av, qa, Ta, P, F_all, d_all, zb_all,
            M, C, K, Fg, omega2, crail, perm, amp, theta_scale, wheel_s0, speed,
            kf, cf, preloaded, Pc, k2, slab_of, Xf, Ms, Om2, cslab, Kiso, Ciso, G,
            gen, sgen, Yw_s, forces, work, zr_run, vr_run, F_run, wheel_work,
        )  # fmt: skip
        for j in range(4):
            if P[j] == 0.0:
                loss_steps[j] += 1
        for i in range(N):
            if F_all[i] > Fmax[i]:
                Fmax[i] = F_all[i]
            if F_all[i] < Fmin[i]:
                Fmin[i] = F_all[i]
            if d_all[i] > dmax[i]:
                dmax[i] = d_all[i]
            if d_all[i] < dmin[i]:
                dmin[i] = d_all[i]
        if step % decimation == 0:
            r = step // decimation
            for j in range(4):
                out_P[r, j] = P[j]
            for a in range(10):
                out_Xv[r, a] = Xv[a]
            for m in range(n_rec):
                i = rec[m]
                out_F[r, m] = F_all[i]
                out_d[r, m] = d_all[i]
                out_zb[r, m] = zb_all[i]
                out_zr[r, m] = d_all[i] + zb_all[i]
        if step % 64 == 0 or step == n_steps:
            for a in range(10):
                runaway = forces.shape[0] == 0 and abs(Xv[a]) > 1.0  # > 1 m or 1 rad
                if not np.isfinite(Xv[a]) or runaway:
                    return step + 1, a
            for k in range(NM):
                if not np.isfinite(q[k]):
                    return step + 1, 10 + k
            for k in range(nsd):
                if not np.isfinite(T[k]):
                    return step + 1, 10 + NM + k
    return 0, -1
