"""Benchmark of the whole pipeline on a cached clip FE model (issue 3: ≤ global + 50 ms).

Prints medians of the stages. Run: ``.venv/bin/python benchmarks/bench_pipeline.py``.
"""

from __future__ import annotations

import argparse
import statistics

from vtts import Scenario, run_pipeline


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    run_pipeline(Scenario())  # compile, and fill the FE unit-solution cache
    stages = [run_pipeline(Scenario()).timings for _ in range(args.repeats)]
    med = {k: statistics.median(t[k] for t in stages) for k in stages[0]}
    extra = med["local_s"] + med["fatigue_s"]
    print(f"pipeline, paper case, median of {args.repeats}:")
    for k, v in med.items():
        print(f"  {k:10s} {1e3 * v:8.1f} ms")
    print(f"  local + fatigue on top of the global run: {1e3 * extra:.1f} ms (target ≤ 50 ms)")


if __name__ == "__main__":
    main()
