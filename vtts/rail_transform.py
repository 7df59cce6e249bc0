"""Rail ↔ fastener coupling by discrete sine transforms instead of a dense Φ product.

Fasteners sit at s_i = (i + ½) a on a rail of length L = N a, so the mode shapes
sampled there are the DST kernel:

    Yk(s_i) = A sin(π k (2i + 1) / (2N)),   A = sqrt(2 / (mr L)),

hence Zr(s_i) = Σk Yk(s_i) qk is a DST-III of q and the generalised fastener
forces Σi Fi Yk(s_i) a DST-II of F: O(N log N) per step instead of O(N · NM).
Modes N < k < 2N take the same values at the fasteners as mode 2N − k (aliasing),
so they fold onto it. Uses scipy.fft inside numba (rocket-fft).
"""

from __future__ import annotations

import scipy.fft
from numba import njit

__all__ = ["modal_to_fasteners", "fasteners_to_modal", "max_modes"]


def max_modes(n_fasteners: int) -> int:
    """Largest NM the folding supports, 2N − 1."""
    return 2 * n_fasteners - 1


@njit(cache=True)
def modal_to_fasteners(q, amp, work, out):
    """out[r] = Σk Yk(s_r) qk at the N fasteners in running order (DST-III).

    ``work`` is a length-N scratch array.
    """
    N = out.shape[0]
    for i in range(N):
        work[i] = 0.0
    for k in range(q.shape[0]):
        m = k + 1  # mode number
        if m <= N:
            work[m - 1] += q[k]
        else:
            work[2 * N - m - 1] += q[k]  # alias of mode 2N − m
    y = scipy.fft.dst(work, type=3)  # y_i = (−1)^i x_{N−1} + 2 Σ x_k sin(π(2i+1)(k+1)/2N)
    last = work[N - 1]
    for i in range(N):
        sign = 1.0 if i % 2 == 0 else -1.0
        out[i] = 0.5 * amp * (y[i] + sign * last)


@njit(cache=True)
def fasteners_to_modal(F, amp, out):
    """out[k] = Σi Fi Y(k+1)(s_i) for the NM modes, F in running order (DST-II)."""
    N = F.shape[0]
    y = scipy.fft.dst(F, type=2)  # y_k = 2 Σ F_n sin(π(k+1)(2n+1)/2N)
    for k in range(out.shape[0]):
        m = k + 1
        out[k] = 0.5 * amp * (y[m - 1] if m <= N else y[2 * N - m - 1])
