"""The report's sections: one function per section, ``(ReportContext) -> Section``.

Each returns markdown, its figures and the notes of what it could not show (no
surrogate, too few samples, no pipeline outputs), said in place. Order:
:data:`SECTIONS`.
"""

from __future__ import annotations

import platform
import sys
import warnings
from importlib.metadata import PackageNotFoundError, version

import numpy as np
import pandas as pd

from studies.report import figures as F
from studies.report.document import Section, Writer, fmt
from studies.report.labels import input_quantity, is_life, output_quantity

__all__ = [
    "PAPER",
    "SECTIONS",
    "baseline_section",
    "doe_section",
    "findings_section",
    "sensitivity_section",
    "study_section",
    "surrogate_section",
]

# The seed paper's case and fatigue chain (FR1, 120 km/h, FST -> MRT)
PAPER = {
    "speed_kmh": 120.0,
    "clip": "FR1",
    "max_stress_mpa": 1050.0,
    "min_stress_mpa": 535.0,
    "goodman_amplitude_mpa": 681.22,
    "life_cycles": 1_093_956.4,
    "life_days": 134.0,
    "design_cycles": 5e6,
}
PACKAGES = (
    "vtts",
    "numpy",
    "scipy",
    "pandas",
    "scikit-learn",
    "SALib",
    "matplotlib",
    "numba",
    "scikit-fem",
    "rainflow",
    "joblib",
)
MIN_SAMPLES_FOR_PLOTS = 2
NEAR = ("FL3", "FL2", "FL1", "FR1", "FR2", "FR3")


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def _life_outputs(ctx) -> list[str]:
    return [o for o in ctx.settings.outputs if is_life(o)]


def _pair(definition):
    """(x, y) inputs of the response-surface maps, and a note when not speed × ks."""
    cont = [p.name for p in definition.parameters if not p.categorical]
    if "speed_kmh" in cont and "slab.support_stiffness" in cont:
        return "speed_kmh", "slab.support_stiffness", None
    if len(cont) >= 2:
        return (
            cont[0],
            cont[1],
            (
                "the study does not vary both speed_kmh and slab.support_stiffness; the maps are "
                f"over its first two continuous inputs, {cont[0]} × {cont[1]}"
            ),
        )
    return None, None, None


def _reference_point(definition) -> dict:
    return {
        p.name: (p.level_names[0] if p.categorical else p.reference())
        for p in definition.parameters
    }


def _design_speeds(ctx, output: str, model) -> list[dict]:
    """Highest speed whose lower 95 % life bound meets the design life, per level and ks."""
    from surrogates import ExtrapolationWarning, inverse_query

    params = {p.name: p for p in ctx.definition.parameters}
    if "speed_kmh" not in params or params["speed_kmh"].categorical:
        return []
    ref = _reference_point(ctx.definition)
    ref.pop("speed_kmh")
    cat = next((p for p in ctx.definition.parameters if p.categorical), None)
    levels = list(cat.level_names) if cat else [None]
    ks = params.get("slab.support_stiffness")
    ks_values = [None] if ks is None or ks.categorical else [ks.low, ks.reference(), ks.high]
    rows = []
    for level in levels:
        for k in ks_values:
            fixed = dict(ref)
            if level is not None:
                fixed[cat.name] = level
            if k is not None:
                fixed["slab.support_stiffness"] = k
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ExtrapolationWarning)
                r = inverse_query(model, "speed_kmh", ctx.design_life_days, fixed, level=0.95)
            rows.append({"level": level, "ks": k, "result": r})
    return rows


# ================================================================ findings
def findings_section(ctx) -> Section:
    """The answers first: baseline life against the paper, drivers, design speeds."""
    w = Writer("findings", "Findings")
    ok, total = len(ctx.ok), len(ctx.design)
    failed = int((ctx.table["status"] == "failed").sum()) if len(ctx.table) else 0
    items = [
        f"Study **{ctx.name}**: {ok} of {total} samples ok, {failed} failed, "
        f"{total - len(ctx.table)} not run."
    ]
    b = ctx.baseline
    if b is not None and b.runs:
        for direction, run in b.runs.items():
            s = run.summary
            if "life_days_paper_rule_FR1" in s:
                items.append(
                    f"Baseline {direction}: FR1 clip Smax = {fmt(s['max_stress_mpa_FR1'])} MPa, "
                    f"life {fmt(s['life_days_paper_rule_FR1'])} d by the paper's rule "
                    f"(paper: {PAPER['max_stress_mpa']:g} MPa, {PAPER['life_days']:g} d); "
                    f"worst clip {s.get('worst_clip', '?')}: "
                    f"{fmt(s.get('life_days_rainflow'))} d (rainflow + Miner)."
                )
            elif "fastener_force_amplitude_kn_FR1" in s:
                items.append(
                    f"Baseline {direction}: FR1 fastener force "
                    f"{fmt(s['fastener_force_amplitude_kn_FR1'])} kN, clip displacement "
                    f"{fmt(s.get('clip_displacement_amplitude_mm_FR1'))} mm (no clip stresses: "
                    "global model only)."
                )
    lives = [o for o in _life_outputs(ctx) if o in ctx.sobol]
    if lives:
        from surrogates import ranking_table

        out = lives[0]
        rank = ranking_table({out: ctx.sobol[out]})
        words = ", then ".join(
            f"{input_quantity(r.parameter).text} (ST = {r.ST:.2f} ± {r.ST_conf:.2f})"
            for r in rank.itertuples()
        )
        items.append(f"Clip fatigue life ({out}) is driven by {words}.")
    else:
        items.append("Which parameters drive clip life: not available (see Sensitivity).")
    for out in _life_outputs(ctx):
        model = ctx.surrogates.get(out)
        if model is None:
            continue
        for row in _design_speeds(ctx, out, model):
            if row["ks"] is None or row["ks"] != _reference_point(ctx.definition).get(
                "slab.support_stiffness"
            ):
                continue
            r = row["result"]
            where = f"{row['level']}, " if row["level"] else ""
            items.append(
                f"Design life {ctx.design_life_days:.0f} d ({ctx.design_cycles:.3g} cycles) at "
                f"{where}ks = {row['ks'] / 1e6:.3g} MN/m, from {out}: {r.message}."
            )
        break
    w.bullets(items)
    return w.section()


# ================================================================ the study
def study_section(ctx) -> Section:
    """Definition, sample counts, failures, run time, provenance."""
    d = ctx.definition
    w = Writer("study", "The study")
    if d.description:
        w.p(d.description)
    w.table(
        ["setting", "value"],
        [
            ["name", d.name],
            ["sampler", d.sampler + (f" (blocks of {d.block})" if d.block else "")],
            ["samples planned", str(len(ctx.design))],
            ["study seed", str(d.seed)],
            ["model", f"`{d.model}`" if d.model else "vtts.run_pipeline(scenario).summary()"],
            ["results", f"`{ctx.study_dir}`"],
        ],
        right=set(),
    )
    rows = []
    for p in d.parameters:
        q = input_quantity(p.name)
        if p.categorical:
            rng, scale = ", ".join(p.level_names), "levels, equally likely"
        else:
            rng = f"{fmt(p.low * q.factor)} – {fmt(p.high * q.factor)} {q.unit}"
            scale = p.scale
        rows.append([f"`{p.name}`", q.label, rng, scale])
    w.h("Parameters")
    w.table(["parameter", "meaning (unit)", "range", "scale"], rows, right=set())
    if d.fixed:
        w.p("Fixed for every sample (on top of `vtts.Scenario()` defaults):")
        w.bullets(f"`{k}` = {v!r}" for k, v in d.fixed.items())
    w.h("Samples and run time")
    t = ctx.table
    n_ok = len(ctx.ok)
    n_failed = int((t["status"] == "failed").sum()) if len(t) else 0
    pending = len(ctx.design) - len(t)
    model_time = float(pd.to_numeric(t["wall_time_s"], errors="coerce").sum()) if len(t) else 0.0
    finished = sorted(r["finished"] for r in ctx.records if r.get("finished"))
    hosts = sorted({str(r.get("host")) for r in ctx.records if r.get("host")})
    w.table(
        ["", "value"],
        [
            ["ok", str(n_ok)],
            ["failed", str(n_failed)],
            ["not run (pending)", str(pending)],
            ["model time, sum over samples", f"{model_time:.1f} s"],
            [
                "model time per sample, median",
                f"{pd.to_numeric(t['wall_time_s'], errors='coerce').median():.3g} s"
                if len(t)
                else "–",
            ],
            [
                "first / last sample finished",
                f"{finished[0]} / {finished[-1]}" if finished else "–",
            ],
            ["hosts", ", ".join(hosts) or "–"],
        ],
    )
    if n_failed:
        w.h("Failures")
        failed = t[t["status"] == "failed"]
        rows = []
        for _, r in failed.head(20).iterrows():
            inputs = ", ".join(f"{n} = {_short(r[n])}" for n in d.names)
            error = str(r["error"] or "").splitlines()[0][:160] if r["error"] else "?"
            rows.append([str(int(r["sample"])), inputs, f"`{error}`"])
        w.table(["sample", "inputs", "error"], rows, right={0})
        if len(failed) > 20:
            w.p(f"… and {len(failed) - 20} more (`vtts study status {ctx.study_dir}`).")
    else:
        w.p("No sample failed.")
    w.h("Provenance")
    versions = t["code_version"].value_counts() if len(t) else pd.Series(dtype=int)
    from studies.version import code_version

    rows = [
        [
            "code version of the samples",
            "; ".join(f"{v} ({c})" for v, c in versions.items()) or "–",
        ],
        ["code version of this report", code_version()],
        ["Python", f"{platform.python_version()} ({sys.platform})"],
        ["packages", ", ".join(f"{p} {_version(p)}" for p in PACKAGES)],
        ["seeds", _seeds(ctx)],
        ["study run", f"{finished[0]} → {finished[-1]} (UTC)" if finished else "–"],
        [
            "analysis",
            f"{ctx.analysis['finished']} (UTC), {ctx.analysis['wall_time_s']:.1f} s"
            if ctx.analysis
            else "not run",
        ],
        ["report built", f"{ctx.built.isoformat()} (UTC)"],
    ]
    w.table(["", "value"], rows, right=set())
    w.h("Study file (as run)")
    w.code(d.to_toml(), "toml")
    return w.section()


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _seeds(ctx) -> str:
    d = ctx.definition
    parts = [f"study seed {d.seed} (sample i: SeedSequence({d.seed}).spawn(n)[i])"]
    if "irregularity.seed" in d.fixed:
        parts.append(f"irregularity seed fixed at {d.fixed['irregularity.seed']}")
    elif "irregularity.seed" not in d.names:
        parts.append("irregularity seed = each sample's seed")
    if len(ctx.table):
        seeds = ctx.table["seed"].tolist()
        parts.append(
            "sample seeds "
            + ", ".join(str(s) for s in seeds[:3])
            + (", …" if len(seeds) > 3 else "")
        )
    parts.append(f"analysis seed {ctx.settings.seed} (GP restarts, folds, Sobol' sample)")
    return "; ".join(parts)


# ================================================================ the baseline
def baseline_section(ctx) -> Section:
    """The base scenario in both directions, in the paper's terms (Figs 7–11, fatigue)."""
    from vtts import plots

    w = Writer("baseline", "Baseline: the study's base scenario in both directions")
    b = ctx.baseline
    if b is None:
        w.note(
            "the baseline (the paper's Figs 7–11 and the fatigue chain)",
            "not requested (report built with --no-baseline)",
        )
        return w.section()
    base = ctx.definition.base_scenario()
    q = input_quantity("slab.support_stiffness")
    w.p(
        f"The study's base scenario (`vtts.Scenario()` with the study's `[fixed]` values): "
        f"v = {base.speed_kmh:g} km/h, ks = {base.slab.support_stiffness * q.factor:g} MN/m, "
        f"kf = {base.fastener.stiffness / 1e6:g} MN/m, fastener seat `{base.fastener.seat}`, "
        f"run in both directions with `{b.runner}`. The paper's case is 120 km/h. "
        "Fasteners FL1, FL2, … lie before the transition line, FR1, FR2, … after it; FL "
        "are on the floating-slab track (FST), FR on the monolithic track (MRT)."
    )
    for note in b.notes:
        w.note("part of the baseline", note)
    if not b.runs:
        return w.section()
    w.bullets(f"{d}: {r.source}" for d, r in b.runs.items())
    results = {d: r.global_result for d, r in b.runs.items()}
    w.h("Fastener forces (paper Figs 7 and 8)")
    w.figure(
        "fig07_fastener_force_histories",
        F.from_pyplot(plots.fastener_force_histories(results)),
        "Paper Fig. 7: fastener force F (compression +) at FL3…FR3 against time, "
        "(a) FST→MRT, (b) MRT→FST.",
    )
    fig = F.move_legends_outside(F.from_pyplot(plots.amplitudes_by_fastener(results, "force")))
    w.figure(
        "fig08_fastener_force_amplitudes",
        fig,
        "Paper Fig. 8: largest (amplitude) and smallest fastener force by fastener; "
        "the dashed line is −Pc, the clips' preload.",
    )
    summaries = {d: r.summary for d, r in b.runs.items()}
    rows = []
    for lab in [*NEAR, "FL10", "FR10"]:
        key = f"fastener_force_amplitude_kn_{lab}"
        if all(key in s for s in summaries.values()):
            row = [lab] + [fmt(s[key]) for s in summaries.values()]
            row += [fmt(s.get(f"fastener_tension_max_kn_{lab}")) for s in summaries.values()]
            row += [fmt(s.get(f"clip_displacement_amplitude_mm_{lab}")) for s in summaries.values()]
            rows.append(row)
    dirs = list(summaries)
    if rows:
        w.table(
            ["fastener"]
            + [f"force amplitude {d} (kN)" for d in dirs]
            + [f"largest tension {d} (kN)" for d in dirs]
            + [f"clip d amplitude {d} (mm)" for d in dirs],
            rows,
        )
        w.bullets(_paper_findings(summaries))
    w.h("Clip displacements (paper Figs 9 and 10)")
    w.figure(
        "fig09_clip_displacement_histories",
        F.from_pyplot(plots.clip_displacement_histories(results)),
        "Paper Fig. 9: clip displacement d = Zr − Zb (rail pressed toward its seat +) at "
        "FL3…FR3 against time.",
    )
    fig = F.move_legends_outside(F.from_pyplot(plots.amplitudes_by_fastener(results, "disp")))
    w.figure(
        "fig10_clip_displacement_amplitudes",
        fig,
        "Paper Fig. 10: largest and smallest clip displacement by fastener.",
    )
    w.h("Clip stress at its peak (paper Fig. 11)")
    shown = False
    for d, r in b.runs.items():
        if r.nephogram is not None:
            clip = r.summary.get("worst_clip", "?")
            w.figure(
                f"fig11_nephogram_{d.replace('->', '_to_')}",
                r.nephogram.read_bytes(),
                f"Paper Fig. 11: stress nephogram of the clip at {clip} at its peak, "
                f"{d}; hot spot: {r.summary.get('hot_spot', '?')}.",
            )
            shown = True
    if not shown:
        w.note(
            "the clip stress nephogram (Fig. 11)",
            "the pipeline's local result wrote no PNG"
            if b.local
            else "the baseline runs have no clip FE part (global model only)",
        )
    w.h("Fatigue chain beside the paper's")
    _fatigue_chain(w, ctx, summaries)
    return w.section()


def _paper_findings(summaries: dict) -> list[str]:
    """The paper's qualitative findings (Sec. 'Evaluation'), checked on this run."""
    out = []
    for d, s in summaries.items():
        amps = {
            k.rsplit("_", 1)[1]: v
            for k, v in s.items()
            if k.startswith("fastener_force_amplitude_kn_")
        }
        if not amps:
            continue
        largest, smallest = max(amps, key=amps.get), min(amps, key=amps.get)
        out.append(
            f"{d}: largest force amplitude at {largest} ({fmt(amps[largest])} kN), smallest at "
            f"{smallest} ({fmt(amps[smallest])} kN) — paper: FR1 largest, FL1 smallest "
            f"({'agrees' if (largest, smallest) == ('FR1', 'FL1') else 'differs'})."
        )
    if len(summaries) == 2 and all(
        "clip_displacement_amplitude_mm_FR1" in s for s in summaries.values()
    ):
        (d1, s1), (d2, s2) = summaries.items()
        a, b = s1["clip_displacement_amplitude_mm_FR1"], s2["clip_displacement_amplitude_mm_FR1"]
        out.append(
            f"Clip displacement amplitude at FR1: {fmt(a)} mm ({d1}) vs {fmt(b)} mm ({d2}), "
            f"{100 * (b - a) / a:+.0f} % — paper: direction has little influence."
        )
    return out


def _fatigue_chain(w: Writer, ctx, summaries: dict) -> None:
    from vtts.fatigue import PSNCurve, paper_rule_life

    base = ctx.definition.base_scenario()
    curve = PSNCurve.from_fatigue(base.fatigue)
    check = paper_rule_life(
        PAPER["max_stress_mpa"] * 1e6,
        PAPER["min_stress_mpa"] * 1e6,
        base.material.ultimate_strength,
        curve,
        base.traffic,
    )
    header = [
        "case",
        "clip",
        "Smax (MPa)",
        "Smin (MPa)",
        "S₋₁ Goodman (MPa)",
        "N (cycles)",
        "life, paper's rule (d)",
        "life, rainflow + Miner (d)",
    ]
    rows = [
        [  # as published
            "paper, 120 km/h FST→MRT",
            PAPER["clip"],
            "1050",
            "535",
            "681.22",
            "1093956.4",
            "134",
            "–",
        ],
        [
            "paper's Smax, Smin through vtts.fatigue",
            PAPER["clip"],
            PAPER["max_stress_mpa"],
            PAPER["min_stress_mpa"],
            check.amplitude / 1e6,
            check.cycles,
            check.days,
            "–",
        ],
    ]
    have = False
    for d, s in summaries.items():
        for clip, suffix in (("FR1", "_FR1"), (s.get("worst_clip"), "")):
            if f"max_stress_mpa{suffix}" not in s or (not suffix and clip == "FR1"):
                continue  # the worst clip is FR1: one row
            have = True
            rows.append(
                [
                    f"this run, {d}" + (" (worst clip)" if not suffix else ""),
                    str(clip),
                    s[f"max_stress_mpa{suffix}"],
                    s[f"min_stress_mpa{suffix}"],
                    s[f"goodman_amplitude_mpa{suffix}"],
                    s[f"life_cycles{suffix}"],
                    s[f"life_days_paper_rule{suffix}"],
                    s[f"life_days_rainflow{suffix}"],
                ]
            )
    w.table(header, rows, right=set(range(2, len(header))))
    w.p(
        f"Goodman: S₋₁ = Sa / (1 − Sm/Sb), Sb = {base.material.ultimate_strength / 1e6:g} MPa "
        f"(paper eq. 24); P–S–N: lg N = {curve.a:.6g} − {curve.b:g} lg S (paper eq. 23, "
        f"{curve.survival:.0%} survival; constants [est], through the paper's point); "
        f"{ctx.cycles_per_day:g} cycles per day (one per wheelset pass; the paper's traffic). "
        f"Design: {ctx.design_cycles:.3g} cycles = {ctx.design_life_days:.0f} d."
    )
    if not have:
        w.note(
            "this run's fatigue chain",
            "the baseline summaries have no clip stresses (global model only)",
        )
        return
    fig = F.life_by_fastener_figure(summaries, ctx.design_life_days, PAPER["life_days"])
    if fig is None:
        w.note("clip lives by fastener", "the summaries have no life_days_rainflow_<clip> keys")
    else:
        w.figure(
            "clip_life_by_fastener",
            fig,
            "Clip life (rainflow + Miner, log axis) at every recorded fastener, both "
            "directions; dashed: the design life; star: the paper's FR1 life.",
        )


# ================================================================ the DOE
def doe_section(ctx) -> Section:
    """Coverage of the parameter space; outputs against each input."""
    w = Writer("doe", "Design of experiments")
    d = ctx.definition
    w.p(
        f"{len(ctx.design)} samples planned by the {d.sampler} sampler over "
        f"{len(d.parameters)} parameters; {len(ctx.ok)} ok."
    )
    cat = next((p for p in d.parameters if p.categorical), None)
    if cat is not None and len(ctx.design):
        counts = ctx.design[cat.name].value_counts()
        w.table(
            [f"{cat.name} level", "planned", "ok"],
            [
                [
                    lv,
                    str(int(counts.get(lv, 0))),
                    str(int((ctx.ok[cat.name] == lv).sum()) if len(ctx.ok) else 0),
                ]
                for lv in cat.level_names
            ],
        )
    fig = F.coverage_figure(ctx.design, ctx.table, d) if len(ctx.design) else None
    if fig is None:
        w.note("the coverage plot", "the study has no continuous parameter")
    else:
        w.figure(
            "doe_coverage",
            fig,
            "Coverage of the parameter space: histograms of the planned samples (diagonal) "
            "and pairs of inputs; failed samples are red crosses.",
        )
    if len(ctx.ok) < MIN_SAMPLES_FOR_PLOTS:
        w.note(
            "the outputs against the inputs",
            f"{len(ctx.ok)} ok sample(s); at least {MIN_SAMPLES_FOR_PLOTS} are needed",
        )
        return w.section()
    outputs = [o for o in ctx.settings.outputs if o in ctx.ok.columns]
    missing = [o for o in ctx.settings.outputs if o not in ctx.ok.columns]
    if missing:
        w.note(
            f"the output(s) {', '.join(missing)}",
            "not in the results table (the study's model does not return them)",
        )
    fig = F.outputs_vs_inputs_figure(ctx.ok, d, outputs) if outputs else None
    if fig is None:
        w.note("the outputs against the inputs", "no pipeline outputs in the table")
        return w.section()
    w.figure(
        "doe_outputs_vs_inputs",
        fig,
        "Each output against each input (ok samples, coloured by level); lives on a log "
        "axis, an infinite life (no damaging cycle) as a triangle on the top edge.",
    )
    rows = []
    for o in outputs:
        y = pd.to_numeric(ctx.ok[o], errors="coerce").to_numpy(float)
        fin = y[np.isfinite(y)]
        rows.append(
            [
                f"`{o}`",
                output_quantity(o).unit,
                str(int(np.isfinite(y).sum())),
                fmt(fin.min()) if fin.size else "–",
                fmt(np.median(fin)) if fin.size else "–",
                fmt(fin.max()) if fin.size else "–",
                str(int(np.isinf(y).sum())),
            ]
        )
    w.table(["output", "unit", "finite", "min", "median", "max", "∞"], rows, right={2, 3, 4, 5, 6})
    return w.section()


# ================================================================ the surrogate
def surrogate_section(ctx) -> Section:
    """LOO parity, Q², coverage; response-surface maps with the design life; S–N curve."""
    from surrogates import cross_validate
    from surrogates.plots import parity_plot

    w = Writer("surrogate", "Surrogates")
    for out, why in ctx.missing.items():
        w.note(
            f"a surrogate of {out}",
            why + f" (`vtts study run … --analyse` or "
            f"`vtts surrogate fit {ctx.study_dir} --output {out}`)",
        )
    if ctx.surrogates:
        rows = []
        for out, model in ctx.surrogates.items():
            cv = cross_validate(model, k=min(5, len(model.y_train_)), seed=ctx.settings.seed)
            scale = "log10" if model.transform_.kind == "log10" else "linear"
            if model.transform_.cap is not None:
                scale += f", {model.n_capped_} capped at {fmt(model.transform_.cap)}"
            rows.append(
                [
                    f"`{out}`",
                    str(len(model.y_train_)),
                    scale,
                    f"{model.nu_:g}",
                    f"{cv['q2_loo']:.3f}",
                    f"{cv['rmse_loo']:.3g}",
                    f"{cv['coverage_loo']:.0%}",
                    f"{cv['q2_kfold']:.3f}",
                    f"{cv['coverage_kfold']:.0%}",
                    "yes" if model.adequate_ else "**no**",
                ]
            )
        w.p(
            "Gaussian-process surrogates (Matérn, one length scale per input; see "
            "`surrogates/README.md`). Scores on the GP scale (log10 for lives); coverage is "
            "the share of held-out samples inside their 95 % predictive interval."
        )
        w.table(
            [
                "output",
                "n",
                "scale",
                "ν",
                "LOO Q²",
                "LOO RMSE",
                "LOO coverage",
                "5-fold Q²",
                "5-fold coverage",
                f"adequate (Q² ≥ {ctx.settings.q2_threshold})",
            ],
            rows,
            right=set(range(1, 10)) - {2},
        )
        logged = (ctx.analysis or {}).get("outputs", {})
        caveats = [
            f"`{out}`: {msg}"
            for out in ctx.surrogates
            for msg in logged.get(out, {}).get("warnings", [])
        ]
        if caveats:
            w.p("Warnings raised when the surrogates were fitted:")
            w.bullets(caveats)
        w.h("Leave-one-out parity")
        for out, model in ctx.surrogates.items():
            fig = parity_plot(model, label=output_quantity(out).label)
            w.figure(
                f"parity_{out}",
                F.move_legends_outside(fig, "below"),
                f"{out}: observed against leave-one-out prediction with 95 % intervals "
                "(red: outside).",
            )
    w.h("Response surfaces of clip life")
    _response_surfaces(w, ctx)
    w.h("S–N curve with the operating points")
    _sn_curve(w, ctx)
    return w.section()


def _response_surfaces(w: Writer, ctx) -> None:
    lives = [o for o in _life_outputs(ctx) if o in ctx.surrogates]
    if not lives:
        w.note(
            "the response-surface maps of clip life",
            "no surrogate of a life output ("
            + ", ".join(_life_outputs(ctx) or ["none"])
            + " requested)",
        )
        return
    x, y, why = _pair(ctx.definition)
    if x is None:
        w.note("the response-surface maps", "the study varies fewer than two continuous inputs")
        return
    if why:
        w.p(why + ".")
    others = {
        k: v
        for k, v in _reference_point(ctx.definition).items()
        if k not in (x, y)
        and not (next(p for p in ctx.definition.parameters if p.name == k).categorical)
    }
    for out in lives:
        model = ctx.surrogates[out]
        fig = F.response_surface_figure(
            model, ctx.definition, out, x, y, ctx.design_life_days, ctx.ok
        )
        fixed = (
            "; other inputs at mid-range: "
            + ", ".join(f"{k} = {_short(v)}" for k, v in others.items())
            if others
            else ""
        )
        w.figure(
            f"response_surface_{out}",
            fig,
            f"Median {out} predicted by the surrogate over {x} × {y}, per direction; solid "
            f"line: median = design life {ctx.design_life_days:.0f} d "
            f"({ctx.design_cycles:.3g} cycles / {ctx.cycles_per_day:g} per day); dashed: "
            f"lower one-sided 95 % bound = design life{fixed}.",
        )
        rows = []
        for r in _design_speeds(ctx, out, model):
            res = r["result"]
            if res.status == "crossing":
                value = f"{res.value:.1f} km/h"
            elif res.status == "whole_range":
                value = f"≥ {res.value:g} km/h (the whole range)"
            else:
                low = next(p.low for p in ctx.definition.parameters if p.name == "speed_kmh")
                value = f"none ≥ {low:g} km/h"
            rows.append(
                [r["level"] or "–", fmt(r["ks"] / 1e6) if r["ks"] else "–", value, res.status]
            )
        if rows:
            w.p(
                f"Highest speed at which the lower one-sided 95 % bound of {out} still meets "
                f"the design life ({ctx.design_life_days:.0f} d), from the surrogate:"
            )
            w.table(["direction", "ks (MN/m)", "highest speed", "status"], rows, right={1, 2})


def _sn_curve(w: Writer, ctx) -> None:
    from vtts.fatigue import PSNCurve

    base = ctx.definition.base_scenario()
    curve = PSNCurve.from_fatigue(base.fatigue)
    points = [
        {
            "label": "paper, FR1 120 km/h",
            "amplitude_mpa": PAPER["goodman_amplitude_mpa"],
            "cycles": PAPER["life_cycles"],
            "marker": "*",
            "color": "k",
        }
    ]
    b = ctx.baseline
    if b is not None:
        for n, (d, r) in enumerate(b.runs.items()):
            s = r.summary
            for clip, suffix, marker in (("FR1", "_FR1", "o"), (s.get("worst_clip"), "", "s")):
                if f"goodman_amplitude_mpa{suffix}" in s and (suffix or clip != "FR1"):
                    points.append(
                        {
                            "label": f"baseline {d}, {clip}",
                            "amplitude_mpa": s[f"goodman_amplitude_mpa{suffix}"],
                            "cycles": s[f"life_cycles{suffix}"],
                            "marker": marker,
                            "color": F.LEVEL_COLORS[n],
                        }
                    )
    doe = None
    if {"goodman_amplitude_mpa", "life_cycles"} <= set(ctx.ok.columns):
        doe = (
            pd.to_numeric(ctx.ok["goodman_amplitude_mpa"], errors="coerce"),
            pd.to_numeric(ctx.ok["life_cycles"], errors="coerce"),
        )
    else:
        w.note(
            "the study's samples on the S–N curve",
            "the table has no goodman_amplitude_mpa / life_cycles columns",
        )
    if len(points) == 1:
        w.note("the baseline's operating points", "the baseline has no clip stresses")
    w.figure(
        "sn_curve",
        F.sn_curve_figure(curve, points, ctx.design_cycles, doe),
        "P–S–N curve of 60Si2Mn (paper eq. 23; log axes) with the operating points: the "
        "paper's, the baseline's FR1 and worst clip, the study's samples.",
    )


# ================================================================ sensitivity
def sensitivity_section(ctx) -> Section:
    """Sobol' S1/ST with intervals (sampling and metamodel parts) and the ranking."""
    from surrogates import ranking_table

    w = Writer("sensitivity", "Sensitivity: which parameters drive clip fatigue life")
    logged = (ctx.analysis or {}).get("outputs", {})
    for out in ctx.settings.outputs:
        if out in ctx.sobol:
            continue
        why = (
            logged.get(out, {}).get("sobol")
            if out in ctx.surrogates
            else ctx.missing.get(out, "no surrogate")
        )
        w.note(f"Sobol' indices of {out}", why or "not computed")
    if not ctx.sobol:
        return w.section()
    for out, df in ctx.sobol.items():
        w.h(f"{out}")
        meta = logged.get(out, {}).get("sobol_attrs", {})
        parts = "sampling and metamodel" if "S1_sd_gp" in df else "sampling only"
        w.figure(
            f"sobol_{out}",
            F.sobol_figure(df, out),
            f"Sobol' indices of {'log10 ' if is_life(out) else ''}{out}: bars S1 and ST; "
            f"whiskers: 95 % interval ({parts}); thick grey: the sampling part.",
        )
        rows = []
        for param, r in df.iterrows():
            lo1, hi1 = (r.S1_lo, r.S1_hi) if "S1_lo" in df else (r.S1 - r.S1_conf, r.S1 + r.S1_conf)
            loT, hiT = (r.ST_lo, r.ST_hi) if "ST_lo" in df else (r.ST - r.ST_conf, r.ST + r.ST_conf)
            row = [
                input_quantity(param).text,
                f"{r.S1:.3f}",
                f"{lo1:.3f} – {hi1:.3f}",
                f"{r.ST:.3f}",
                f"{loT:.3f} – {hiT:.3f}",
            ]
            if "S1_sd_gp" in df:
                row += [
                    f"{r.S1_sd_mc:.3f} / {r.ST_sd_mc:.3f}",
                    f"{r.S1_sd_gp:.3f} / {r.ST_sd_gp:.3f}",
                ]
            row.append(str(r.get("flag", "")) or "–")
            rows.append(row)
        header = ["parameter", "S1", "S1 95 %", "ST", "ST 95 %"]
        if "S1_sd_gp" in df:
            header += ["sd sampling S1 / ST", "sd metamodel S1 / ST"]
        w.table(header + ["flag"], rows, right=set(range(1, len(header))))
        if meta:
            w.p("Settings: " + ", ".join(f"{k} = {_short(v)}" for k, v in meta.items()) + ".")
        caveats = logged.get(out, {}).get("sobol_warnings", [])
        if caveats:
            w.p("Caveats raised while the indices were computed:")
            w.bullets(caveats)
    w.h("Ranking")
    rank = ranking_table(ctx.sobol)
    w.table(
        ["output", "rank", "parameter", "ST", "S1", "order resolved"],
        [
            [
                f"`{r.output}`",
                str(r.rank),
                input_quantity(r.parameter).text,
                f"{r.ST:.3f} ± {r.ST_conf:.3f}",
                f"{r.S1:.3f} ± {r.S1_conf:.3f}",
                "yes" if r.distinct_from_next else "no",
            ]
            for r in rank.itertuples()
        ],
        right={1, 3, 4},
    )
    lives = [o for o in ctx.sobol if is_life(o)]
    if lives:
        out = lives[0]
        sub = rank[rank.output == out]
        top = sub.iloc[0]
        text = (
            f"**Answer:** clip fatigue life (`{out}`, as log10) is driven first by "
            f"{input_quantity(top.parameter).text} (ST = {top.ST:.2f})"
        )
        if len(sub) > 1:
            rest = ", ".join(
                f"{input_quantity(r.parameter).text} ({r.ST:.2f})"
                for r in sub.iloc[1:].itertuples()
            )
            text += f", then {rest}"
            text += (
                ". The first place is resolved (its interval lies above the next)."
                if top.distinct_from_next
                else ". The first two overlap within their intervals: more samples would "
                "separate them."
            )
        w.p(text)
    else:
        w.note("the answer for clip life", "no Sobol' indices of a life output")
    return w.section()


SECTIONS = (
    findings_section,
    study_section,
    baseline_section,
    doe_section,
    surrogate_section,
    sensitivity_section,
)
