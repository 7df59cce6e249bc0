"""Study files: parse, validate and describe a design of experiments over scenarios.

A study file is TOML with three tables and optional others::

    [study]                       # name, sampler, samples, seed; model, block optional
    [parameters]                  # dotted scenario path -> {low, high[, scale]} or {levels}
    [fixed]                       # dotted scenario path -> value, for every sample
    [analysis]                    # optional: surrogates, Sobol', report (studies.analysis)
    [[points]]                    # sampler = "points" only: the samples (studies.points)

Every check runs here, before anything is evaluated; a bad file raises
:class:`StudyError` naming the file, the key and the reason.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import tomli_w

from studies.analysis import AnalysisSettings, parse_analysis
from studies.points import parse_points
from vtts import Scenario, ScenarioError

__all__ = ["Parameter", "StudyDefinition", "StudyError", "load_study", "parse_study", "SAMPLERS"]

SAMPLERS = ("lhs", "sobol", "factorial", "points")
SCALES = ("linear", "log")
_STUDY_KEYS = {"name", "description", "sampler", "samples", "seed", "model", "block"}
_RANGE_KEYS = {"low", "high", "scale", "points"}
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_MODEL = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_][\w.]*$")


class StudyError(ValueError):
    """A study file (or definition) that cannot run.

    Parameters
    ----------
    file : str
        The study file (or ``"<study>"`` for a definition built in code).
    key : str
        The offending key, e.g. ``parameters."slab.support_stiffness".low``.
    reason : str
        What is wrong and what is allowed.
    """

    def __init__(self, file: str, key: str, reason: str):
        self.file, self.key, self.reason = file, key, reason
        super().__init__(f"{file}: {key}: {reason}")


@dataclass(frozen=True)
class Parameter:
    """One varied scenario field.

    Parameters
    ----------
    name : str
        Dotted scenario path (``speed_kmh``, ``slab.support_stiffness``); also the
        column name in the results table.
    low, high : float or None
        Range of a continuous parameter, in the field's own units (``low < high``).
    scale : str
        ``"linear"`` or ``"log"`` (uniform in log of the value; needs ``low > 0``).
    levels : tuple or None
        Values of a categorical parameter, as written in the study file.
    points : int or None
        Grid points of a continuous parameter under the factorial sampler.
    integer : bool
        True when the scenario field is an integer: values are whole numbers in
        ``[low, high]``.
    """

    name: str
    low: float | None = None
    high: float | None = None
    scale: str = "linear"
    levels: tuple | None = None
    points: int | None = None
    integer: bool = False

    @property
    def categorical(self) -> bool:
        """True for a parameter given by ``levels``."""
        return self.levels is not None

    @property
    def level_names(self) -> tuple[str, ...]:
        """Levels as the strings stored in the results table."""
        return tuple(_level_name(v) for v in self.levels or ())

    def reference(self):
        """A representative value: first level, or the (geometric) mid-range."""
        if self.categorical:
            return self.levels[0]
        mid = math.sqrt(self.low * self.high) if self.scale == "log" else (self.low + self.high) / 2
        return round(mid) if self.integer else mid


@dataclass(frozen=True)
class StudyDefinition:
    """A validated study: what to vary, what to fix, how to sample, which model.

    Parameters
    ----------
    name : str
        Study name; results go to ``<results root>/<name>/``.
    sampler : str
        ``"lhs"`` (optimised Latin hypercube), ``"sobol"`` (scrambled, nested
        prefixes), ``"factorial"`` (full grid) or ``"points"`` (given points).
    samples : int
        Number of samples (for ``factorial``: the grid size; for ``points``: the
        number of points).
    seed : int
        Study seed, >= 0: entropy of the design and of every sample's seed.
    parameters : tuple of Parameter
        Varied fields, in file order (the order of the design's columns).
    fixed : dict
        Dotted path -> value applied to ``vtts.Scenario()`` for every sample.
    model : str or None
        ``"package.module:function"`` evaluator; None = the pipeline (see
        :func:`studies.evaluate.default_evaluator`).
    block : int or None
        LHS block size: the design is a sequence of independent optimised LHS
        blocks of this size, so raising ``samples`` appends blocks and keeps the
        earlier samples. None = the block recorded with earlier results, else
        ``samples``.
    description : str
        Free text.
    analysis : AnalysisSettings or None
        The ``[analysis]`` table (None: not given; defaults apply when analysed).
    points : tuple of dict
        ``points`` sampler only: {parameter name: value} of every sample, in order
        (see :mod:`studies.points`).
    source : str
        File the definition was read from (not part of equality).
    """

    name: str
    sampler: str
    samples: int
    seed: int
    parameters: tuple[Parameter, ...]
    fixed: dict = field(default_factory=dict)
    model: str | None = None
    block: int | None = None
    description: str = ""
    analysis: AnalysisSettings | None = None
    points: tuple = ()
    source: str = field(default="<study>", compare=False)

    @property
    def names(self) -> list[str]:
        """Parameter names in design order."""
        return [p.name for p in self.parameters]

    def problem(self) -> dict:
        """SALib-style problem dict (the contract with ``surrogates``).

        Returns
        -------
        dict
            ``names``; ``bounds`` ([low, high] in the parameter's own units, None
            for categoricals); ``levels`` {name: [level strings]}; ``scale``
            {name: "log" | "linear"} for the continuous ones.
        """
        return {
            "names": self.names,
            "bounds": [None if p.categorical else [p.low, p.high] for p in self.parameters],
            "levels": {p.name: list(p.level_names) for p in self.parameters if p.categorical},
            "scale": {p.name: p.scale for p in self.parameters if not p.categorical},
        }

    def base_scenario(self) -> Scenario:
        """``vtts.Scenario()`` with the ``[fixed]`` overrides applied (not validated)."""
        return Scenario().replace(**self.fixed)

    def with_(self, **changes) -> StudyDefinition:
        """Copy with fields changed (e.g. ``samples``, ``block``)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain dict in study-file layout (``to_toml`` / ``parse_study`` round trip)."""
        study = {"name": self.name, "sampler": self.sampler}
        study["samples"] = self.samples
        study["seed"] = self.seed
        for key in ("model", "block"):
            if getattr(self, key) is not None:
                study[key] = getattr(self, key)
        if self.description:
            study["description"] = self.description
        params = {}
        for p in self.parameters:
            if p.categorical:
                params[p.name] = {"levels": list(p.levels)}
            else:
                params[p.name] = {"low": p.low, "high": p.high, "scale": p.scale}
                if p.points is not None:
                    params[p.name]["points"] = p.points
        out = {"study": study, "parameters": params, "fixed": dict(self.fixed)}
        if self.analysis is not None:
            out["analysis"] = self.analysis.to_dict()
        if self.points:
            out["points"] = [dict(p) for p in self.points]
        return out

    def to_toml(self) -> str:
        """Study-file text of this definition."""
        return tomli_w.dumps(self.to_dict())


def load_study(path: str | Path) -> StudyDefinition:
    """Read and validate a study file.

    Raises
    ------
    StudyError
        Naming the file, the key and the reason, for any invalid content.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise StudyError(str(path), "-", f"cannot read the study file ({exc.strerror})") from None
    return parse_study(text, source=str(path))


def parse_study(text: str, source: str = "<study>") -> StudyDefinition:
    """Parse and validate study-file text (see :func:`load_study`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(source, "-", f"not valid TOML ({exc})") from None
    return _Checker(source).definition(data)


# ---------------------------------------------------------------- checking
class _Checker:
    """Validation of one study file; every failure names file, key and reason."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, reason: str):
        raise StudyError(self.source, key, reason)

    def definition(self, data: dict) -> StudyDefinition:
        for key in data:
            if key not in ("study", "parameters", "fixed", "analysis", "points"):
                self.fail(
                    key,
                    "unknown table; allowed: [study], [parameters], [fixed], [analysis], "
                    "[[points]]",
                )
        study = self.table(data, "study", required=True)
        for key in study:
            if key not in _STUDY_KEYS:
                self.fail(f"study.{key}", f"unknown key; allowed: {sorted(_STUDY_KEYS)}")
        name = self.string(study, "name", required=True)
        if not _NAME.match(name):
            self.fail("study.name", f"{name!r}: use letters, digits, '_', '-', '.' only")
        sampler = self.string(study, "sampler", required=True)
        if sampler not in SAMPLERS:
            self.fail("study.sampler", f"{sampler!r} is not one of {SAMPLERS}")
        seed = self.integer(study, "seed", minimum=0, required=True)
        given = sampler in ("factorial", "points")  # samples follow from the grid / the points
        samples = self.integer(study, "samples", minimum=1, required=not given)
        block = self.integer(study, "block", minimum=1)
        if block is not None and sampler != "lhs":
            self.fail("study.block", "only the lhs sampler is generated in blocks")
        model = self.string(study, "model")
        if model is not None and not _MODEL.match(model):
            self.fail("study.model", f"{model!r}: expected 'package.module:function'")
        description = self.string(study, "description") or ""
        analysis = None
        if "analysis" in data:
            analysis = parse_analysis(self.table(data, "analysis"), self.fail)

        fixed = _flatten_fixed(self.table(data, "fixed"))
        raw_params = _flatten_parameters(self.table(data, "parameters"))
        base = self.base(fixed)
        params = [self.parameter(name, spec, sampler, base) for name, spec in raw_params.items()]
        for p in params:
            if p.name in fixed:
                self.fail(_pkey(p.name), "is both a parameter and in [fixed]; keep one")
        if not params and sampler != "factorial":
            self.fail("parameters", f"the {sampler} sampler needs at least one parameter")
        if sampler == "factorial":
            grid = math.prod(len(p.levels) if p.categorical else p.points for p in params)
            if samples is not None and samples != grid:
                self.fail("study.samples", f"= {samples}, but the factorial grid has {grid} points")
            samples = grid
        points = parse_points(data.get("points"), params, sampler, self.fail)
        if sampler == "points":
            if samples is not None and samples != len(points):
                self.fail("study.samples", f"= {samples}, but [[points]] has {len(points)}")
            samples = len(points)
        definition = StudyDefinition(
            name=name,
            sampler=sampler,
            samples=samples,
            seed=seed,
            parameters=tuple(params),
            fixed=fixed,
            model=model,
            block=block,
            description=description,
            analysis=analysis,
            points=points,
            source=self.source,
        )
        self.reference(definition)
        return definition

    # -- scalar helpers
    def table(self, data: dict, key: str, required: bool = False) -> dict:
        if key not in data:
            if required:
                self.fail(key, "missing table")
            return {}
        if not isinstance(data[key], dict):
            self.fail(key, "must be a table")
        return data[key]

    def string(self, table: dict, key: str, required: bool = False) -> str | None:
        if key not in table:
            if required:
                self.fail(f"study.{key}", "missing")
            return None
        if not isinstance(table[key], str):
            self.fail(f"study.{key}", f"{table[key]!r} must be a string")
        return table[key]

    def integer(self, table: dict, key: str, minimum: int, required: bool = False) -> int | None:
        if key not in table:
            if required:
                self.fail(f"study.{key}", "missing")
            return None
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            self.fail(f"study.{key}", f"{v!r} must be an integer >= {minimum}")
        return v

    # -- scenario checks
    def base(self, fixed: dict) -> Scenario:
        scenario = Scenario()
        for key, value in fixed.items():
            try:
                scenario = scenario.replace(**{key: value})
            except ScenarioError as exc:
                self.fail(_fkey(key), _scenario_reason(exc))
        return scenario

    def apply(self, key: str, scenario: Scenario, name: str, value, check: bool = True):
        """``scenario.replace(name=value)`` (validated if ``check``); an unknown field
        is blamed on the parameter, any other refusal on ``key``."""
        try:
            out = scenario.replace(**{name: value})
            if check:
                out.validate()
        except ScenarioError as exc:
            if str(exc.allowed).startswith("a field of"):
                self.fail(_pkey(name), _scenario_reason(exc))
            self.fail(key, _scenario_reason(exc))
        return out

    def parameter(self, name: str, spec, sampler: str, base: Scenario) -> Parameter:
        key = _pkey(name)
        if not isinstance(spec, dict):
            self.fail(key, "must be a table {low, high[, scale]} or {levels = [...]}")
        if "levels" in spec:
            extra = set(spec) - {"levels"}
            if extra:
                self.fail(f"{key}.{sorted(extra)[0]}", "a parameter with levels takes no range")
            return self.categorical(name, spec["levels"], base)
        for k in spec:
            if k not in _RANGE_KEYS:
                self.fail(f"{key}.{k}", f"unknown key; allowed: levels or {sorted(_RANGE_KEYS)}")
        for k in ("low", "high"):
            if k not in spec:
                self.fail(f"{key}.{k}", "missing (or give levels = [...])")
            v = spec[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                self.fail(f"{key}.{k}", f"{v!r} must be a finite number")
        low, high = spec["low"], spec["high"]
        if not low < high:
            self.fail(key, f"low = {low!r} must be < high = {high!r}")
        scale = spec.get("scale", "linear")
        if scale not in SCALES:
            self.fail(f"{key}.scale", f"{scale!r} is not one of {SCALES}")
        if scale == "log" and low <= 0:
            self.fail(f"{key}.low", f"{low!r}: a log-scale parameter needs low > 0")
        points = spec.get("points")
        if sampler == "factorial":
            if isinstance(points, bool) or not isinstance(points, int) or points < 2:
                self.fail(f"{key}.points", f"{points!r}: factorial needs an integer >= 2")
        elif points is not None:
            self.fail(f"{key}.points", "only the factorial sampler uses grid points")
        probe = self.apply(f"{key}.low", base, name, low, check=False)
        integer = _is_int(_get(probe, name))
        if integer and not (float(low).is_integer() and float(high).is_integer()):
            self.fail(key, f"{name} is an integer field; low and high must be whole numbers")
        if integer:
            low, high = int(low), int(high)
            if points is not None and points > high - low + 1:
                self.fail(f"{key}.points", f"{points} > the {high - low + 1} integers in range")
        else:
            low, high = float(low), float(high)
        return Parameter(name, low, high, scale, None, points, integer)

    def categorical(self, name: str, levels, base: Scenario) -> Parameter:
        key = f"{_pkey(name)}.levels"
        if not isinstance(levels, list) or not levels:
            self.fail(key, "must be a non-empty list of values")
        seen = set()
        for i, level in enumerate(levels):
            if not isinstance(level, (str, int, float, bool)):
                self.fail(f"{key}[{i}]", f"{level!r}: levels are strings or numbers")
            if _level_name(level) in seen:
                self.fail(f"{key}[{i}]", f"{level!r} is listed twice")
            seen.add(_level_name(level))
            self.apply(f"{key}[{i}]", base, name, level, check=False)
        return Parameter(name, levels=tuple(levels))

    def reference(self, d: StudyDefinition) -> None:
        """Validate the scenario with every parameter at its reference value, then
        each parameter at both ends of its range (every level) with the others at
        their references."""
        base = d.base_scenario()
        ref = {p.name: p.reference() for p in d.parameters}
        try:
            base.replace(**ref).validate()
        except ScenarioError as exc:
            owner = exc.field if exc.field in ref else None
            if owner is not None:
                self.fail(_pkey(owner), _scenario_reason(exc))
            key = _fkey(exc.field) if exc.field in d.fixed else "fixed"
            self.fail(key, _scenario_reason(exc))
        for p in d.parameters:
            others = base.replace(**{k: v for k, v in ref.items() if k != p.name})
            if p.categorical:
                for i, level in enumerate(p.levels):
                    self.apply(f"{_pkey(p.name)}.levels[{i}]", others, p.name, level)
            else:
                self.apply(f"{_pkey(p.name)}.low", others, p.name, p.low)
                self.apply(f"{_pkey(p.name)}.high", others, p.name, p.high)


# ---------------------------------------------------------------- helpers
def _pkey(name: str) -> str:
    return f'parameters."{name}"' if "." in name else f"parameters.{name}"


def _fkey(name: str) -> str:
    return f'fixed."{name}"' if "." in name else f"fixed.{name}"


def _scenario_reason(exc: ScenarioError) -> str:
    if str(exc.allowed).startswith("a field of"):
        return f"unknown scenario field ({exc})"
    return str(exc)


def _level_name(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _get(obj, path: str):
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _flatten_fixed(table: dict, prefix: str = "") -> dict:
    """TOML nesting (``irregularity.seed = 0`` unquoted) -> dotted paths.

    A table that names an irregularity ``kind`` replaces the whole sub-object and
    stays a table.
    """
    out = {}
    for k, v in table.items():
        path = prefix + k
        if isinstance(v, dict) and not (path == "irregularity" and "kind" in v):
            out.update(_flatten_fixed(v, path + "."))
        else:
            out[path] = v
    return out


def _flatten_parameters(table: dict, prefix: str = "") -> dict:
    """Unquoted dotted keys nest in TOML; a parameter spec is the first table that
    holds ``levels`` or a range key."""
    out = {}
    for k, v in table.items():
        path = prefix + k
        if isinstance(v, dict) and v and not (set(v) & (_RANGE_KEYS | {"levels"})):
            out.update(_flatten_parameters(v, path + "."))
        else:
            out[path] = v
    return out
