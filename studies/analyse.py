"""Analyse a finished study: a GP surrogate per output, Sobol' indices, a log.

The files land where ``vtts surrogate`` puts them, ``<study>/surrogates/``:
``<output>.json|.npz`` (the surrogate), ``<output>_parity.png``,
``sobol_<output>.csv``, ``ranking.csv`` and ``analysis.json`` (what was done,
what was skipped and why, scores, seeds, timings), which the report reads.

Conventions (the same as ``vtts surrogate fit``): an output whose name contains
``life`` is modelled as log10 with a cap — ``life_cap_days`` for lives in days,
that × the base scenario's cycles per day for lives in cycles; other outputs on
their own scale. Sobol' indices are computed only on surrogates whose
leave-one-out Q² reaches ``q2_threshold``: an inadequate surrogate is fitted,
saved and reported, but its indices are not (the report says so).
"""

from __future__ import annotations

import datetime
import json
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from studies.analysis import AnalysisSettings
from studies.store import BOOKKEEPING, load_results
from studies.version import code_version

__all__ = ["AnalysisLog", "analyse_study", "output_transform", "surrogate_dir", "design_life_days"]

MIN_SAMPLES = 8  # below this no surrogate is attempted (GPSurrogate also refuses tiny designs)


def surrogate_dir(study_dir: str | Path) -> Path:
    """Where a study's surrogates and Sobol' tables live."""
    return Path(study_dir) / "surrogates"


def output_transform(output: str, settings: AnalysisSettings, cycles_per_day: float):
    """(transform, cap) of an output: log10 for lives, capped by unit; identity else.

    Parameters
    ----------
    cycles_per_day : float
        Stress cycles per day of the base scenario's traffic, 1/d (converts the
        cap of lives in days to lives in cycles).
    """
    if "life" not in output:
        return "identity", None
    if "cycles" in output:
        return "log10", settings.life_cap_days * cycles_per_day
    return "log10", settings.life_cap_days


def design_life_days(definition, settings: AnalysisSettings) -> tuple[float, float, float]:
    """(design cycles, cycles per day, design life in days) of the base scenario.

    Design life = design cycles / cycles per day (paper §Fatigue: one stress cycle
    per wheelset pass; 5e6 / 8160 = 612.7 d for the paper's traffic).
    """
    from vtts.fatigue import cycles_per_day

    base = definition.base_scenario()
    n_design = settings.design_cycles or base.fatigue.design_cycles
    per_day = cycles_per_day(base.traffic)
    return float(n_design), float(per_day), float(n_design / per_day)


@dataclass(frozen=True)
class AnalysisLog:
    """What :func:`analyse_study` did.

    Attributes
    ----------
    path : Path
        ``analysis.json``.
    outputs : dict
        Per output: ``status`` ("fitted" / "skipped"), ``reason``, scores, Sobol'
        status.
    wall_time_s : float
        Duration, s.
    """

    path: Path
    outputs: dict
    wall_time_s: float

    def lines(self) -> list[str]:
        """One line per output, for the console."""
        out = []
        for name, o in self.outputs.items():
            if o["status"] != "fitted":
                out.append(f"{name}: skipped: {o['reason']}")
                continue
            text = (
                f"{name}: n = {o['n']}, LOO Q² = {o['q2_loo']:.3f}, 95 % coverage = "
                f"{o['coverage_loo']:.0%}, 5-fold Q² = {o['q2_kfold']:.3f}"
            )
            text += "; Sobol' indices computed" if o["sobol"] == "computed" else f"; {o['sobol']}"
            out.append(text)
        return out


def _numeric_outputs(table, problem) -> list[str]:
    skip = set(problem["names"]) | set(BOOKKEEPING)
    return [
        c
        for c in table.columns
        if c not in skip and table[c].dtype.kind in "fi" and table[c].notna().any()
    ]


def analyse_study(
    study_dir: str | Path, settings: AnalysisSettings | None = None, *, log=None
) -> AnalysisLog:
    """Fit a surrogate to each output of ``settings.outputs``, then Sobol' indices.

    Parameters
    ----------
    study_dir : str or Path
        ``<results root>/<name>``.
    settings : AnalysisSettings, optional
        Default: the study's ``[analysis]`` table, else :class:`AnalysisSettings`.
    log : callable(str), optional
        Progress lines (e.g. ``print``).

    Returns
    -------
    AnalysisLog
    """
    from surrogates import (
        GPSurrogate,
        cross_validate,
        ranking_table,
        save_surrogate,
        sobol_indices,
        sobol_indices_metamodel,
    )
    from surrogates.plots import parity_plot

    say = log or (lambda _msg: None)
    t0 = time.perf_counter()
    table, definition = load_results(study_dir)
    settings = settings or definition.analysis or AnalysisSettings()
    problem = definition.problem()
    ok = table[table["status"] == "ok"].reset_index(drop=True) if len(table) else table
    numeric = _numeric_outputs(ok, problem) if len(ok) else []
    _, per_day, _ = design_life_days(definition, settings)
    folder = surrogate_dir(study_dir)
    folder.mkdir(parents=True, exist_ok=True)
    outputs, indices = {}, {}
    for output in settings.outputs:
        entry = {"status": "skipped", "reason": "", "sobol": "not computed"}
        outputs[output] = entry
        if output not in numeric:
            similar = [c for c in numeric if output.split("_")[0] in c][:5] or numeric[:5]
            entry["reason"] = (
                f"not a numeric output of the study's table ({len(numeric)} numeric outputs"
                + (f", e.g. {', '.join(similar)}" if similar else "")
                + ")"
            )
            continue
        finite = ok[output].notna()
        if int(finite.sum()) < MIN_SAMPLES:
            entry["reason"] = f"{int(finite.sum())} ok samples; a surrogate needs >= {MIN_SAMPLES}"
            continue
        transform, cap = output_transform(output, settings, per_day)
        model = GPSurrogate(
            problem,
            transform=transform,
            cap=cap,
            nu=settings.nu,
            random_state=settings.seed,
            q2_threshold=settings.q2_threshold,
        )
        t_fit = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                data = ok[finite]
                model.fit(data[problem["names"]], data[output].to_numpy(float))
        except ValueError as exc:
            entry["reason"] = f"the surrogate refused the data: {exc}"
            continue
        cv = cross_validate(model, k=min(5, len(model.y_train_)), seed=settings.seed)
        save_surrogate(model, folder / output)
        fig = parity_plot(model, label=output)
        fig.savefig(folder / f"{output}_parity.png", dpi=110)
        entry.update(
            status="fitted",
            n=len(model.y_train_),
            transform=transform,
            cap=cap,
            n_capped=model.n_capped_,
            nu="inf" if math.isinf(model.nu_) else model.nu_,
            adequate=bool(model.adequate_),
            warnings=sorted({str(w.message) for w in caught}),
            fit_time_s=time.perf_counter() - t_fit,
            **cv,
        )
        if not model.adequate_:
            entry["sobol"] = (
                f"not computed: leave-one-out Q² = {model.q2_loo_:.3f} is below "
                f"q2_threshold = {settings.q2_threshold}"
            )
            say(f"{output}: surrogate inadequate (Q² = {model.q2_loo_:.3f}); no Sobol' indices")
            continue
        t_sobol = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if settings.realisations > 0:
                df = sobol_indices_metamodel(
                    model,
                    problem,
                    n=settings.sobol_n,
                    seed=settings.seed,
                    realisations=settings.realisations,
                )
            else:
                df = sobol_indices(model, problem, n=settings.sobol_n, seed=settings.seed)
        df.to_csv(folder / f"sobol_{output}.csv")
        indices[output] = df
        entry.update(
            sobol="computed",
            sobol_method=df.attrs.get("method", ""),
            sobol_attrs={k: v for k, v in df.attrs.items() if k != "method"},
            sobol_time_s=time.perf_counter() - t_sobol,
            sobol_warnings=sorted({str(w.message) for w in caught}),
        )
        say(f"{output}: fitted (LOO Q² = {cv['q2_loo']:.3f}) and Sobol' indices computed")
    if indices:
        ranking_table(indices).to_csv(folder / "ranking.csv", index=False)
    else:
        (folder / "ranking.csv").unlink(missing_ok=True)
    for stale in folder.glob("sobol_*.csv"):  # indices of a surrogate refitted as inadequate
        if stale.stem.removeprefix("sobol_") not in indices:
            stale.unlink()
    wall = time.perf_counter() - t0
    doc = {
        "settings": settings.to_dict(),
        "outputs": outputs,
        "samples_ok": int(len(ok)),
        "finished": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "wall_time_s": wall,
        "code_version": code_version(),
    }
    path = folder / "analysis.json"
    path.write_text(json.dumps(doc, indent=2, default=_json_default))
    return AnalysisLog(path=path, outputs=outputs, wall_time_s=wall)


def _json_default(value):
    if hasattr(value, "item"):
        return value.item()
    return str(value)
