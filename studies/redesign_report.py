"""Report section of a redesign: the traditional transition against the best redesigns.

Reads only what :func:`studies.redesign.redesign` wrote in ``<study>/redesign/``;
every life, force, displacement and stress shown for a design comes from its
full-model verification runs (``verification.parquet``), the surrogate's numbers
are labelled as such.

* :func:`pareto_figure`: candidates and their Pareto set by the surrogate (cost
  vs the lower 95 % bound of the worst-case life), the verified designs at
  their full-model life, the design life.
* :func:`by_position_figure`: at one operating point, fastener force, clip
  displacement (largest and smallest), hot-spot stress and clip life at
  FL10…FL1, FR1…FR10, traditional vs recommended.
* :func:`redesign_markdown`: markdown + figures; :func:`redesign_section`: the
  same as a ``studies.report`` section (``fn(ctx) -> Section``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "RedesignTables",
    "load_redesign",
    "pareto_figure",
    "by_position_figure",
    "redesign_markdown",
    "redesign_section",
    "write_pareto_png",
]

LABELS = [f"FL{i}" for i in range(10, 0, -1)] + [f"FR{i}" for i in range(1, 11)]
COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:brown", "tab:pink")


@dataclass(frozen=True)
class RedesignTables:
    """The stored outputs of a redesign (``<study>/redesign/``).

    Attributes
    ----------
    path : Path
    meta : dict
        ``redesign.json``.
    designs, verification, candidates : DataFrame
    """

    path: Path
    meta: dict
    designs: pd.DataFrame
    verification: pd.DataFrame
    candidates: pd.DataFrame

    @property
    def target_days(self) -> float:
        return float(self.meta["design_life_days"])

    @property
    def recommended(self) -> pd.DataFrame:
        d = self.designs
        return d[d["recommended"]].sort_values("rank")

    @property
    def traditional(self) -> pd.Series | None:
        t = self.designs[self.designs["design_id"] == "T"]
        return t.iloc[0] if len(t) else None


def load_redesign(study_dir: str | Path) -> RedesignTables:
    """Read ``<study_dir>/redesign/`` (written by :func:`studies.redesign.redesign`).

    Raises
    ------
    FileNotFoundError
        If the redesign has not been run (``vtts design <study_dir>``).
    """
    path = Path(study_dir) / "redesign"
    if not (path / "redesign.json").exists():
        raise FileNotFoundError(f"{path}: no redesign results; run `vtts design {study_dir}` first")
    return RedesignTables(
        path=path,
        meta=json.loads((path / "redesign.json").read_text()),
        designs=pd.read_parquet(path / "designs.parquet"),
        verification=pd.read_parquet(path / "verification.parquet"),
        candidates=pd.read_parquet(path / "candidates.parquet"),
    )


def _figure(w: float, h: float) -> Figure:
    fig = Figure(figsize=(w, h), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def pareto_figure(t: RedesignTables) -> Figure:
    """Cost vs worst-case life: surrogate candidates, Pareto set, verified designs."""
    fig = _figure(8.0, 5.0)
    ax = fig.add_subplot()
    c = t.candidates
    ax.scatter(
        c["cost_fastener_equivalents"],
        c["life_lower_days"],
        s=6,
        color="0.75",
        label="candidate designs (surrogate, lower 95 % bound)",
    )
    front = c[c["pareto"]].sort_values("cost_fastener_equivalents")
    ax.step(
        front["cost_fastener_equivalents"],
        front["life_lower_days"],
        where="post",
        color="tab:orange",
        lw=1.5,
        label="Pareto set (surrogate, lower 95 % bound)",
    )
    d = t.designs
    for _, row in d.iterrows():
        x = row["cost_fastener_equivalents"]
        lo = row["surrogate_worst_lower_days"]
        full = row["life_full_worst_days"]
        is_trad = row["design_id"] == "T"
        color = "black" if is_trad else ("tab:green" if row["recommended"] else "tab:red")
        ax.plot([x, x], [lo, full], color=color, lw=0.8, ls=":")
        ax.scatter([x], [lo], marker="o", facecolors="none", edgecolors=color, s=40)
        ax.scatter([x], [full], marker="D", color=color, s=36)
        ax.annotate(
            row["design_id"],
            (x, full),
            xytext=(4, -12 if is_trad else 4),
            textcoords="offset points",
        )
    kinds = [
        (
            d["recommended"] & (d["design_id"] != "T"),
            "tab:green",
            "recommended redesign: full-model worst life",
        ),
        (~d["recommended"] & (d["design_id"] != "T"), "tab:red", "not recommended (full model)"),
        (d["design_id"] == "T", "black", "traditional (T): full-model worst life"),
    ]
    for present, color, label in kinds:
        if present.any():
            ax.scatter([], [], marker="D", color=color, label=label)
    ax.axhline(
        t.target_days, color="tab:blue", ls="--", lw=1, label=f"design life {t.target_days:.0f} d"
    )
    horizon = t.meta["settings"].get("horizon_days")
    if horizon:
        ax.axhline(
            horizon,
            color="0.4",
            ls=":",
            lw=1,
            label=f"horizon {horizon:.0f} d: more life buys nothing",
        )
    ax.set_yscale("log")
    ax.set_xscale("symlog", linthresh=1.0)  # the cheapest designs (C = 0, 1, 2 …) stay apart
    ax.set_xlim(left=-0.3)
    ax.set_xlabel("cost proxy C (fastener-equivalents per rail line; symlog axis)")
    ax.set_ylabel("worst clip life FL1…FR5, worst speed & direction (d)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def write_pareto_png(t: RedesignTables, path: str | Path | None = None, dpi: int = 110) -> Path:
    """Write :func:`pareto_figure` (default ``<study>/redesign/pareto.png``)."""
    path = Path(path) if path is not None else t.path / "pareto.png"
    pareto_figure(t).savefig(path, dpi=dpi)
    return path


def _run_at(t: RedesignTables, design_id: str, speed, direction) -> pd.Series | None:
    v = t.verification
    sel = (v["design_id"] == design_id) & (v["status"] == "ok")
    if speed is not None and "speed_kmh" in v:
        sel &= np.isclose(v["speed_kmh"].astype(float), float(speed))
    if direction is not None and "direction" in v:
        sel &= v["direction"] == direction
    rows = v[sel]
    return rows.iloc[0] if len(rows) else None


def comparison_point(t: RedesignTables) -> tuple:
    """(speed, direction) where the traditional transition's clips fare worst
    (else the first recommended design's worst point)."""
    ref = (
        t.traditional
        if t.traditional is not None
        else (t.recommended.iloc[0] if len(t.recommended) else None)
    )
    if ref is None:
        return None, None
    return ref.get("worst_full_speed_kmh"), ref.get("worst_full_direction")


def by_position_figure(t: RedesignTables, design_ids: list[str], speed, direction) -> Figure:
    """Force, clip displacement, stress and life by fastener at one operating point."""
    fig = _figure(10.0, 8.0)
    axes = fig.subplots(4, 1, sharex=True)
    runs = [_run_at(t, did, speed, direction) for did in design_ids]
    lives = [
        float(r.get(f"life_days_rainflow_{lab}", np.nan))
        for r in runs
        if r is not None
        for lab in LABELS
    ]
    top = 3 * max([v for v in lives if np.isfinite(v)] + [t.target_days])  # for "no cycle"
    x = np.arange(len(LABELS))
    panels = [
        ("fastener_force_amplitude_kn_", "largest fastener force (kN)", False),
        ("clip_displacement_amplitude_mm_", "clip displacement (mm)", False),
        ("max_stress_mpa_", "largest hot-spot stress (MPa)", False),
        ("life_days_rainflow_", "clip life, rainflow (d)", True),
    ]
    for k, (did, run) in enumerate(zip(design_ids, runs, strict=True)):
        if run is None:
            continue
        color = "black" if did == "T" else COLORS[k % len(COLORS)]
        name = "traditional" if did == "T" else did
        for ax, (prefix, _, log) in zip(axes, panels, strict=True):
            y = np.array([float(run.get(prefix + lab, np.nan)) for lab in LABELS])
            if log:  # no damaging cycle: drawn above the finite lives, as a triangle
                inf = np.isinf(y)
                y = np.where(inf, top, y)
                ax.scatter(x[inf], y[inf], marker="^", color=color, s=18)
            ax.plot(x, y, marker="o", ms=3, color=color, label=name)
            if prefix == "clip_displacement_amplitude_mm_":
                lo = np.array(
                    [float(run.get("clip_displacement_min_mm_" + lab, np.nan)) for lab in LABELS]
                )
                ax.plot(x, lo, marker="v", ms=3, ls="--", color=color)
    for ax, (_, ylabel, log) in zip(axes, panels, strict=True):
        ax.set_ylabel(ylabel, fontsize=8)
        ax.axvline(9.5, color="0.5", lw=0.8)
        if log:
            ax.set_yscale("log")
            ax.axhline(t.target_days, color="tab:blue", ls="--", lw=1)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    axes[1].set_title("solid: largest (toward the seat), dashed: smallest", fontsize=8)
    axes[3].set_title("▲: no damaging cycle; dashed: design life", fontsize=8)
    axes[-1].set_xticks(x, LABELS, rotation=90)
    axes[-1].set_xlabel("fastener (the transition line between FL1 and FR1)")
    return fig


def _f(v, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    if isinstance(v, float | int | np.floating | np.integer):
        v = float(v)
        if abs(v) >= 1e7:
            return f"{v:.2e}"
        return f"{v:.0f}" if abs(v) >= 10 ** (digits - 1) else f"{v:.{digits}g}"
    return str(v)


def _life_columns(d: pd.DataFrame) -> list[str]:
    return [c for c in d.columns if c.startswith("life_full_days_")]


def redesign_markdown(study_dir: str | Path) -> tuple[str, list[tuple[str, str, Figure]]]:
    """The section body (markdown) and its figures ``[(name, caption, Figure)]``.

    Every life in the tables is the full model's (verification runs); the
    surrogate's median and 5–95 % interval at the same point, and its error in
    decades, are beside it.
    """
    t = load_redesign(study_dir)
    m = t.meta
    target = t.target_days
    rec = t.recommended
    lines = [
        f"Which transition gives the clips FL1…FL5, FR1…FR5 their design life of "
        f"{m['design_cycles']:.3g} cycles ({target:.0f} d at {m['cycles_per_day']:.0f} cycles/d) "
        f"at every speed of the study and in both directions, with the least extra "
        f"construction? Objective: `{m['objective']}` at the worst operating point; cost "
        "proxy C in fastener-equivalents per rail line (`studies.redesign_cost`: 1 per "
        f"special fastener, {m['settings']['cost']['spring']:g} per extra isolator spring, "
        f"{m['settings']['cost']['joint']:g} per extra slab joint).",
        "",
        f"Search: a GP of log10 life ({m['final_surrogate']['training_runs']} full-model runs, "
        f"leave-one-out Q² = {m['final_surrogate']['q2_loo']:.3f}); candidates judged by the "
        "surrogate's **lower one-sided 95 % bound** at their worst speed and direction; the "
        "chosen designs were **re-run with the full pipeline** at both ends of the speed "
        "range (and the surrogate's worst speed) in both directions. The lives below are the "
        "full model's; the surrogate's prediction is that of the round that chose the design, "
        "made before its runs.",
        "",
    ]
    cols = _life_columns(t.designs)
    header = [
        "design",
        "measures",
        "C",
        *[c.removeprefix("life_full_days_") for c in cols],
        "worst (d)",
        "at",
        "surrogate median [5–95 %] (d)",
        "error (decades)",
        "verdict",
    ]
    rows = []
    order = pd.concat(
        [
            t.designs[t.designs["design_id"] == "T"],
            rec[rec["design_id"] != "T"],
            t.designs[~t.designs["recommended"] & (t.designs["design_id"] != "T")],
        ]
    )
    for _, d in order.iterrows():
        verdict = (
            ("recommended #" + str(int(d["rank"])))
            if d["recommended"]
            else (
                "meets, not on the full-model front"
                if d["meets_design_life"]
                else "misses the design life"
            )
        )
        rows.append(
            [
                "traditional" if d["design_id"] == "T" else d["design_id"],
                d["design"],
                _f(d["cost_fastener_equivalents"]),
                *[_f(d[c]) for c in cols],
                _f(d["life_full_worst_days"]),
                f"{_f(d.get('worst_full_speed_kmh'))} km/h {d.get('worst_full_direction')} "
                f"({d.get('worst_full_clip')})",
                f"{_f(d.get('surrogate_median_days'))} [{_f(d.get('surrogate_q05_days'))}, "
                f"{_f(d.get('surrogate_q95_days'))}]",
                _f(d.get("surrogate_error_decades"), 2),
                verdict,
            ]
        )
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c).replace("|", "/") for c in r) + " |" for r in rows]
    lines.append("")
    figures = [
        (
            "redesign_pareto",
            "Cost against worst-case clip life: surrogate candidates "
            "(lower 95 % bound), their Pareto set, and the verified designs at their "
            "full-model life (diamonds; circles: the surrogate's bound).",
            pareto_figure(t),
        )
    ]
    trad = t.traditional
    redesigns = rec[rec["design_id"] != "T"]
    if len(redesigns) == 0:  # compare with whatever else was verified
        redesigns = t.designs[t.designs["design_id"] != "T"].sort_values("design_id")
    lines.append(_verdict_text(trad, rec, redesigns, target))
    ids = (["T"] if trad is not None else []) + list(redesigns["design_id"])[:4]
    if ids:
        speed, direction = comparison_point(t)
        figures.append(
            (
                "redesign_by_position",
                f"Traditional transition and the best redesigns at {_f(speed)} km/h {direction} "
                "(the traditional transition's worst point), full model: largest fastener force, "
                "clip displacement, hot-spot stress and clip life by fastener.",
                by_position_figure(t, ids, speed, direction),
            )
        )
    return "\n".join(lines) + "\n", figures


def _where(d) -> str:
    return (
        f"{_f(d['life_full_worst_days'])} d ({d['worst_full_clip']}, "
        f"{_f(d['worst_full_speed_kmh'])} km/h {d['worst_full_direction']})"
    )


def _verdict_text(trad, rec, redesigns, target: float) -> str:
    """The answer in words, full-model numbers only."""
    if len(rec) == 0:
        return (
            "**No verified design reaches the design life**: the search space (or the "
            "model) does not allow it; see the designs above."
        )
    if trad is not None and trad["recommended"]:
        text = (
            f"**The traditional transition already gives the clips their design life** "
            f"(full model): worst near-line clip {_where(trad)}, "
            f"{trad['life_full_worst_days'] / target:.3g} × the design life, so no redesign "
            "is needed for clip fatigue in this design space."
        )
        if len(redesigns):
            b = redesigns.iloc[0]
            text += (
                f" The cheapest verified redesign beyond it, {b['design_id']} (C = "
                f"{_f(b['cost_fastener_equivalents'])}: {b['design']}), gives "
                f"{_where(b)}, {b['life_full_worst_days'] / trad['life_full_worst_days']:.3g}"
                " × the traditional transition's."
            )
        return text
    b = rec.iloc[0]
    start = f" from {_where(trad)}" if trad is not None else ""
    return (
        f"The cheapest verified design, {b['design_id']} (C = "
        f"{_f(b['cost_fastener_equivalents'])}: {b['design']}), raises the worst near-line "
        f"clip life{start} to {_where(b)}, {b['life_full_worst_days'] / target:.3g} × the "
        "design life."
    )


def redesign_section(ctx):
    """``studies.report`` section (``fn(ctx) -> Section``): "Transition redesign".

    ``ctx`` is a ``studies.report.context.ReportContext`` (only ``study_dir`` is
    used) or a study results directory. Without redesign results, the section
    says so in place.
    """
    from studies.report.document import Writer

    study_dir = Path(getattr(ctx, "study_dir", ctx))
    w = Writer("redesign", "Transition redesign")
    try:
        text, figures = redesign_markdown(study_dir)
    except FileNotFoundError as exc:
        w.note("the transition redesign", str(exc))
        return w.section()
    w.lines += text.splitlines()
    for name, caption, fig in figures:
        w.figure(name, fig, caption)
    return w.section()
