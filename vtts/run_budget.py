"""Memory and time of a global run, estimated before anything is allocated.

A run of n time steps holds, at its peak, either the static stage (a few dense
matrices of the linearised system, n_state × n_state) or the dynamic one: the
excitation of every step (Z0 under the wheels, their positions, the
irregularity's FFT work) and the output histories of every
``output.decimation``-th step (the loop's record and its copy into the result's
tables). The dynamic stage grows linearly with the step count, so a tiny
``solver.time_step`` would try to allocate terabytes: :func:`check_budget`
refuses such a run with the estimate and the knobs that shrink it.

The constants were measured with :mod:`tracemalloc` (peak of ``simulate_model``)
on 90, 150 and 300 m tracks at decimation 1, 1000 and 1e5: excitation 128–153 B
per step plus 1.0–1.2 MB of irregularity FFT work whatever the length; histories
8 × (2 × (14 + 4 n_rec) + 9) B per stored step (n_rec = 20 → 1 576 B; the measured
excess at decimation 1 matches it to 0.3 %); static stage 5.1–5.3 × 8 n_state² B.
The estimate is 1.04–1.3 times the measured peak in every case (never below).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from vtts.errors import ScenarioError

__all__ = [
    "EXCITATION_BYTES_PER_STEP",
    "EXCITATION_FIXED_BYTES",
    "STATIC_BYTES_PER_ENTRY",
    "STEP_SECONDS_PER_DOF",
    "DEFAULT_MAX_RUN_GIB",
    "RunEstimate",
    "estimate_run",
    "max_run_bytes",
    "check_budget",
]

# Peak memory of the dynamic stage, B: per time step (≈ 150 B measured: the wheel
# positions and Z0 under the four wheels, 32 B each, and one wheel's chirp FFTs at a
# time) and fixed (0.22 MB measured), both rounded up; 90 m and 150 m tracks at
# 120 km/h and the 150 m track at 60 km/h, decimation 1000 (tests/test_run_budget.py).
EXCITATION_BYTES_PER_STEP = 155
EXCITATION_FIXED_BYTES = 400_000

# Peak memory of the static stage per entry of an n_state × n_state matrix, B:
# six float64 matrices (5.1–5.3 measured).
STATIC_BYTES_PER_ENTRY = 48

# Wall time of one loop step per rail mode + fastener, s: 8–12 ns measured on the
# reference machine (2-core Xeon VM, quiet, one core) for NM + N = 500 … 2000
# (benchmarks/bench_global.py, issue 12), up to twice that with the other core
# busy. An estimate stated in messages, not a limit.
STEP_SECONDS_PER_DOF = 15e-9

# Largest run, GiB, unless the environment variable VTTS_MAX_RUN_GIB says
# otherwise: a sixth of the reference machine's 24 GiB, so that a study's two
# samples at a time (one per core) and the parent process keep clear of the
# out-of-memory killer. The paper case needs 0.025 GiB; 4 GiB is ≈ 4.6 million
# steps at decimation 1, 167 times the paper case.
DEFAULT_MAX_RUN_GIB = 4.0


@dataclass(frozen=True)
class RunEstimate:
    """What a global run would cost.

    Attributes
    ----------
    n_steps : float
        Time steps (a float: it may be far beyond any integer worth allocating), –.
    n_out : float
        Stored steps of the histories, n_steps // decimation + 1, –.
    bytes : float
        Peak memory of the excitation and the histories, B.
    seconds : float
        Wall time of the loop at :data:`STEP_SECONDS_PER_DOF`, s.
    """

    n_steps: float
    n_out: float
    bytes: float
    seconds: float


def estimate_run(
    n_steps: float, decimation: int, n_recorded: int, n_dofs: int, n_state: int
) -> RunEstimate:
    """Memory and time of ``n_steps`` steps storing every ``decimation``-th step.

    ``n_recorded`` fasteners have histories (F, d, Zr, Zb); ``n_dofs`` = NM + N
    sets the cost of a step; ``n_state`` = 10 + NM + slab modes the static stage.
    """
    n_out = math.inf if math.isinf(n_steps) else n_steps // decimation + 1
    # one float64 per wheel force, vehicle DOF, recorded F, d, Zr, Zb and 9 more per stored
    # step, held once: the DataFrames wrap the loop's buffers (702–730 B measured at 20 clips)
    per_row = 8 * (4 + 10 + 4 * n_recorded + 9)
    dynamic = EXCITATION_BYTES_PER_STEP * (n_steps + 1) + EXCITATION_FIXED_BYTES
    total = max(STATIC_BYTES_PER_ENTRY * n_state**2, dynamic + per_row * n_out)
    return RunEstimate(n_steps, n_out, total, STEP_SECONDS_PER_DOF * n_steps * n_dofs)


def max_run_bytes() -> float:
    """The memory limit of a run, B: VTTS_MAX_RUN_GIB (GiB) or :data:`DEFAULT_MAX_RUN_GIB`."""
    text = os.environ.get("VTTS_MAX_RUN_GIB")
    if text is None:
        return DEFAULT_MAX_RUN_GIB * 2**30
    try:
        gib = float(text)
    except ValueError:
        gib = math.nan
    if not gib > 0 or math.isinf(gib):
        raise ScenarioError("VTTS_MAX_RUN_GIB", text, "a positive number of GiB (environment)")
    return gib * 2**30


def _size(b: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if b >= scale:
            return f"{b / scale:.3g} {unit}"
    return f"{b / 2**10:.3g} KiB"


def check_budget(est: RunEstimate, time_step: float, decimation: int) -> None:
    """Refuse a run whose memory estimate exceeds :func:`max_run_bytes`.

    The error names ``solver.time_step`` with the estimate, the limit and the
    knobs: ``solver.time_step``, ``output.decimation`` (shrinks the histories,
    not the excitation), the track length (the travel), VTTS_MAX_RUN_GIB.
    """
    limit = max_run_bytes()
    if est.bytes <= limit:
        return
    excitation = EXCITATION_BYTES_PER_STEP * (est.n_steps + 1) + EXCITATION_FIXED_BYTES
    hint = (
        f"raise output.decimation (now {decimation}: it stores every n-th step and shrinks "
        "the histories)"
        if excitation < limit
        else "output.decimation cannot help (the excitation of every step alone is over the limit)"
    )
    raise ScenarioError(
        "solver.time_step",
        time_step,
        f"a run of {est.n_steps:.4g} time steps storing {est.n_out:.4g} of them needs "
        f"≈ {_size(est.bytes)} (excitation {EXCITATION_BYTES_PER_STEP} B per step, "
        f"histories {_size(max(est.bytes - excitation, 0))}), over the limit of {_size(limit)} "
        f"(VTTS_MAX_RUN_GIB, default {DEFAULT_MAX_RUN_GIB:g}), and ≈ {est.seconds:.3g} s of "
        f"time stepping (≈ {STEP_SECONDS_PER_DOF * 1e9:g} ns per step per rail mode and "
        f"fastener, measured); raise solver.time_step (the paper's is 1e-4 s), {hint}, or "
        "shorten the track",
    )
