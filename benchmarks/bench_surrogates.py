"""Speed of the surrogates: fit, Sobol' analysis, one query (medians over repeats).

Targets (issue 5): fit on 256 samples <= 10 s; Sobol with n = 2**14 <= 10 s; one
query <= 10 ms. The problem mimics a track study: speed, log-scaled isolator and
fastener stiffness, slab thickness and running direction (d = 5), with a smooth
made-up log10 life. Default GP settings (Matérn 5/2 + noise, 4 restarts).

    .venv/bin/python benchmarks/bench_surrogates.py [--repeats 3] [--samples 256]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np
from scipy.stats import qmc

from surrogates import (
    GPSurrogate,
    as_problem,
    inverse_query,
    predict_table,
    sobol_indices,
    sobol_indices_metamodel,
)

PROBLEM = {
    "names": [
        "speed_kmh",
        "slab.support_stiffness",
        "fastener.stiffness",
        "slab.thickness",
        "direction",
    ],
    "bounds": [[60.0, 160.0], [3e6, 2e7], [2e7, 8e7], [0.3, 0.5], None],
    "levels": {"direction": ["FST->MRT", "MRT->FST"]},
    "scale": {"slab.support_stiffness": "log", "fastener.stiffness": "log"},
}
POINT = {
    "speed_kmh": 130.0,
    "slab.support_stiffness": 8e6,
    "fastener.stiffness": 4e7,
    "slab.thickness": 0.4,
    "direction": "FST->MRT",
}


def log10_life(X) -> np.ndarray:
    """Made-up smooth log10 life in days: falls with speed (with a resonance dip near
    120 km/h), rises with soft supports."""
    v = X["speed_kmh"].to_numpy(float) / 100
    ks = np.log10(X["slab.support_stiffness"].to_numpy(float) / 1e7)
    kf = np.log10(X["fastener.stiffness"].to_numpy(float) / 4e7)
    h = X["slab.thickness"].to_numpy(float)
    d = np.where(X["direction"] == "MRT->FST", 0.05, 0.0)
    dip = 0.3 * np.exp(-(((v - 1.2) / 0.12) ** 2)) * (1 + ks)
    return 4.2 - 1.2 * v - 0.4 * ks - 0.6 * kf + 0.8 * (h - 0.4) + 0.3 * v * kf + d - dip


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--samples", type=int, default=256)
    args = ap.parse_args()

    problem = as_problem(PROBLEM)
    u = qmc.LatinHypercube(d=problem.dimension, seed=np.random.default_rng(0)).random(args.samples)
    X = problem.from_uniform(u)
    life = 10 ** log10_life(X)

    def fit():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return GPSurrogate(PROBLEM, transform="log10", cap=36525.0).fit(X, life)

    t_fit, model = median_time(fit, args.repeats)
    print(
        f"fit, {args.samples} samples, d = 5 (Matérn 5/2, 4 restarts): median {t_fit:.2f} s"
        f"  [target <= 10 s]  LOO 1 - Q² = {1 - model.q2_loo_:.1e}"
    )

    t_sobol, df = median_time(lambda: sobol_indices(model, PROBLEM, n=2**14), args.repeats)
    print(
        f"sobol_indices, n = 2**14 ({2**14 * 7} GP evaluations + SALib bootstrap): "
        f"median {t_sobol:.2f} s  [target <= 10 s]"
    )
    t_mm, _ = median_time(
        lambda: sobol_indices_metamodel(model, PROBLEM, n=2**14, realisations=64),
        args.repeats,
    )
    print(
        f"sobol_indices_metamodel, n = 2**14, 64 realisations x 20 bootstrap: "
        f"median {t_mm:.2f} s  (no target)"
    )

    model.predict(POINT)  # warm-up
    t_pred, _ = median_time(lambda: model.predict(POINT, return_std=True), 200)
    print(
        f"one query, predict(point, return_std=True): median {t_pred * 1e3:.2f} ms"
        f"  [target <= 10 ms]"
    )
    t_table, _ = median_time(lambda: predict_table(model, POINT), 200)
    print(
        f"one query, predict_table(point) with interval: median {t_table * 1e3:.2f} ms"
        f"  [target <= 10 ms]"
    )
    fixed = {k: v for k, v in POINT.items() if k != "speed_kmh"}
    t_inv, r = median_time(lambda: inverse_query(model, "speed_kmh", 365.0, fixed), 20)
    print(
        f"inverse query (201-point grid + Brent): median {t_inv * 1e3:.1f} ms  (no target): "
        f"{r.message}"
    )
    print(df[["S1", "S1_conf", "ST", "ST_conf"]].round(3).to_string())


if __name__ == "__main__":
    main()
