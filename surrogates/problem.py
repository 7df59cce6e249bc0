"""The input space: a SALib-style problem dict, validated and frozen.

A problem names every input, in order, with either numeric bounds ``[low, high]``
(in the parameter's own units, linear or log scale) or, for a categorical input,
``None`` and a list of level strings::

    {"names": ["speed_kmh", "slab.support_stiffness", "direction"],
     "bounds": [[60.0, 160.0], [3e6, 2e7], None],
     "levels": {"direction": ["FST->MRT", "MRT->FST"]},
     "scale": {"slab.support_stiffness": "log"}}

Everything downstream works in *unit coordinates* ``u``: a continuous input maps
affinely to [0, 1] (in log10 space for a log-scaled input); a categorical input is
carried as its integer level code 0..L-1. Sampling maps a uniform ``u`` in [0, 1)
to the level ``floor(u L)``, so every level is equally likely.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["Problem", "as_problem"]

_KEYS = {"names", "bounds", "levels", "scale", "num_vars", "outputs"}
SCALES = ("linear", "log")


@dataclass(frozen=True)
class Problem:
    """A validated input space.

    Parameters
    ----------
    names : tuple of str
        Input names, in order (e.g. scenario dotted paths).
    bounds : tuple
        ``(low, high)`` per continuous input, in the input's own units; ``None``
        for a categorical input.
    levels : tuple
        Level strings per categorical input; ``None`` for a continuous input.
    scale : tuple of str
        ``"linear"``, ``"log"`` (bounds mapped in log10 space) or
        ``"categorical"`` per input.
    """

    names: tuple[str, ...]
    bounds: tuple[tuple[float, float] | None, ...]
    levels: tuple[tuple[str, ...] | None, ...]
    scale: tuple[str, ...]

    @property
    def dimension(self) -> int:
        """Number of inputs d."""
        return len(self.names)

    def is_categorical(self, i: int) -> bool:
        return self.levels[i] is not None

    def to_dict(self) -> dict:
        """The contract's plain dict (JSON-serialisable)."""
        pairs = list(zip(self.names, self.levels, self.scale, strict=True))
        return {
            "names": list(self.names),
            "bounds": [None if b is None else [b[0], b[1]] for b in self.bounds],
            "levels": {n: list(lv) for n, lv, _ in pairs if lv is not None},
            "scale": {n: s for n, _, s in pairs if s != "categorical"},
        }

    # -- tables in ----------------------------------------------------------------

    def frame(self, X, *, what: str = "X") -> pd.DataFrame:
        """Coerce ``X`` into a DataFrame with exactly the problem's columns, in order.

        ``X`` is a DataFrame (columns named by input), a mapping name -> value or
        values (one query point or several), or an array of shape (n, d) in the
        problem's order. Unknown or missing names raise ``ValueError``.
        """
        if isinstance(X, pd.DataFrame):
            frame = X
        elif isinstance(X, Mapping):
            values = {k: np.atleast_1d(np.asarray(v, dtype=object)) for k, v in X.items()}
            frame = pd.DataFrame(values)
        else:
            arr = np.asarray(X, dtype=object)
            if arr.ndim == 1:
                arr = arr[None, :]
            if arr.ndim != 2 or arr.shape[1] != self.dimension:
                raise ValueError(
                    f"{what} has shape {np.shape(X)}; allowed: (n, {self.dimension}) with columns "
                    f"{list(self.names)}"
                )
            frame = pd.DataFrame(arr, columns=list(self.names))
        unknown = [c for c in frame.columns if c not in self.names]
        if unknown:
            raise ValueError(
                f"{what} has unknown parameter(s) {unknown}; allowed: {list(self.names)}"
            )
        missing = [n for n in self.names if n not in frame.columns]
        if missing:
            raise ValueError(
                f"{what} is missing parameter(s) {missing}; required: all of {list(self.names)}"
            )
        return frame.loc[:, list(self.names)]

    def to_unit(self, X, *, what: str = "X") -> np.ndarray:
        """Unit coordinates, shape (n, d): continuous in [0, 1] (if inside the
        bounds), categorical as level codes 0..L-1.

        Raises ``ValueError`` naming the input for a NaN, a non-number, a
        non-positive value of a log-scaled input or an unknown level.
        """
        frame = self.frame(X, what=what)
        out = np.empty((len(frame), self.dimension))
        for i, name in enumerate(self.names):
            col = frame[name].to_numpy()
            if self.levels[i] is not None:
                lookup = {lv: k for k, lv in enumerate(self.levels[i])}
                bad = [v for v in col if v not in lookup]
                if bad:
                    raise ValueError(
                        f"{what}[{name!r}] = {bad[0]!r} is not a level; allowed: "
                        f"{list(self.levels[i])}"
                    )
                out[:, i] = [lookup[v] for v in col]
                continue
            try:
                x = col.astype(float)
            except (TypeError, ValueError):
                raise ValueError(
                    f"{what}[{name!r}] has a non-numeric value; allowed: numbers in "
                    f"{list(self.bounds[i])}"
                ) from None
            nan = np.flatnonzero(~np.isfinite(x))
            if nan.size:
                raise ValueError(
                    f"{what}[{name!r}] = {x[nan[0]]} at row(s) {nan[:5].tolist()}; allowed: "
                    f"finite numbers in {list(self.bounds[i])}"
                )
            low, high = self.bounds[i]
            if self.scale[i] == "log":
                if np.any(x <= 0):
                    raise ValueError(
                        f"{what}[{name!r}] = {x[x <= 0][0]} is not allowed: the input is "
                        f"log-scaled, values must be > 0 (bounds {[low, high]})"
                    )
                out[:, i] = (np.log10(x) - math.log10(low)) / (math.log10(high) - math.log10(low))
            else:
                out[:, i] = (x - low) / (high - low)
        return out

    def check_inside(self, U: np.ndarray, *, what: str = "X", tol: float = 1e-9) -> None:
        """Raise ``ValueError`` naming the first input outside its declared bounds."""
        for i, name in enumerate(self.names):
            if self.levels[i] is not None:
                continue
            bad = np.flatnonzero((U[:, i] < -tol) | (U[:, i] > 1 + tol))
            if bad.size:
                value = self.from_unit_column(i, U[bad[:1], i])[0]
                raise ValueError(
                    f"{what}[{name!r}] = {value:.6g} is outside the declared bounds; allowed: "
                    f"{list(self.bounds[i])}"
                )

    # -- tables out ---------------------------------------------------------------

    def from_unit_column(self, i: int, u: np.ndarray) -> np.ndarray:
        """Values of input ``i`` at unit coordinates ``u`` (continuous inputs)."""
        low, high = self.bounds[i]
        if self.scale[i] == "log":
            return 10.0 ** (math.log10(low) + u * (math.log10(high) - math.log10(low)))
        return low + u * (high - low)

    def codes_from_uniform(self, i: int, u: np.ndarray) -> np.ndarray:
        """Level codes ``floor(u L)`` for uniforms ``u`` in [0, 1] (categorical input ``i``)."""
        n_levels = len(self.levels[i])
        return np.minimum(np.floor(u * n_levels), n_levels - 1).astype(int)

    def from_uniform(self, U: np.ndarray) -> pd.DataFrame:
        """Inputs at uniforms ``U`` in [0, 1]^d, shape (n, d), as a DataFrame.

        Continuous inputs: uniform in the bounds (log-uniform if log-scaled);
        categorical inputs: level ``floor(u L)``, each level with probability 1/L.
        """
        U = np.asarray(U, dtype=float)
        columns = {}
        for i, name in enumerate(self.names):
            if self.levels[i] is not None:
                codes = self.codes_from_uniform(i, U[:, i])
                columns[name] = np.asarray(self.levels[i], dtype=object)[codes]
            else:
                columns[name] = self.from_unit_column(i, U[:, i])
        return pd.DataFrame(columns)

    def uniform_to_unit(self, U: np.ndarray) -> np.ndarray:
        """Unit coordinates (categoricals as codes) at uniforms ``U`` in [0, 1]^d."""
        out = np.array(U, dtype=float)
        for i in range(self.dimension):
            if self.levels[i] is not None:
                out[:, i] = self.codes_from_uniform(i, out[:, i])
        return out


def as_problem(problem) -> Problem:
    """Validate a SALib-style problem dict (or pass a ``Problem`` through).

    Raises
    ------
    ValueError
        Naming the offending key or input, the value and what is allowed:
        duplicate names, bounds with low >= high or non-finite, a categorical
        without levels, a log-scaled input with low <= 0, unknown keys.
    """
    if isinstance(problem, Problem):
        return problem
    if not isinstance(problem, Mapping):
        raise ValueError(f"problem = {problem!r} is not allowed: a dict with 'names' and 'bounds'")
    unknown = set(problem) - _KEYS
    if unknown:
        raise ValueError(f"problem has unknown key(s) {sorted(unknown)}; allowed: {sorted(_KEYS)}")
    names = problem.get("names")
    if (
        not isinstance(names, Sequence)
        or isinstance(names, str)
        or not names
        or not all(isinstance(n, str) and n for n in names)
    ):
        raise ValueError(
            f"problem['names'] = {names!r} is not allowed: a non-empty list of strings"
        )
    names = tuple(names)
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ValueError(f"problem['names'] has duplicates {dupes}; allowed: unique names")
    if "num_vars" in problem and problem["num_vars"] != len(names):
        raise ValueError(
            f"problem['num_vars'] = {problem['num_vars']!r} is not allowed: must equal "
            f"len(names) = {len(names)}"
        )
    bounds_in = problem.get("bounds")
    if not isinstance(bounds_in, Sequence) or len(bounds_in) != len(names):
        raise ValueError(
            f"problem['bounds'] = {bounds_in!r} is not allowed: a list of {len(names)} entries, "
            "[low, high] or None (categorical)"
        )
    levels_in = problem.get("levels") or {}
    scale_in = problem.get("scale") or {}
    for key, mapping in (("levels", levels_in), ("scale", scale_in)):
        if not isinstance(mapping, Mapping):
            raise ValueError(f"problem[{key!r}] = {mapping!r} is not allowed: a dict name -> value")
        extra = [k for k in mapping if k not in names]
        if extra:
            raise ValueError(
                f"problem[{key!r}] names unknown parameter(s) {extra}; allowed: {list(names)}"
            )
    bounds, levels, scale = [], [], []
    for name, b in zip(names, bounds_in, strict=True):
        if name in levels_in:
            lv = levels_in[name]
            if (
                isinstance(lv, str)
                or not isinstance(lv, Sequence)
                or not lv
                or not all(isinstance(v, str) for v in lv)
                or len(set(lv)) != len(lv)
            ):
                raise ValueError(
                    f"problem['levels'][{name!r}] = {lv!r} is not allowed: a non-empty list of "
                    "unique strings"
                )
            if b is not None:
                raise ValueError(
                    f"problem['bounds'] for categorical {name!r} = {b!r} is not allowed: None"
                )
            if name in scale_in:
                raise ValueError(
                    f"problem['scale'][{name!r}] = {scale_in[name]!r} is not allowed: a "
                    "categorical input has no scale"
                )
            bounds.append(None)
            levels.append(tuple(lv))
            scale.append("categorical")
            continue
        if b is None:
            raise ValueError(
                f"problem['bounds'] for {name!r} = None is not allowed: [low, high], or declare "
                f"problem['levels'][{name!r}] for a categorical input"
            )
        try:
            low, high = (float(v) for v in b)
        except (TypeError, ValueError):
            raise ValueError(
                f"problem['bounds'] for {name!r} = {b!r} is not allowed: [low, high] numbers"
            ) from None
        if not (math.isfinite(low) and math.isfinite(high)) or not low < high:
            raise ValueError(
                f"problem['bounds'] for {name!r} = {[low, high]} is not allowed: finite with "
                "low < high"
            )
        s = scale_in.get(name, "linear")
        if s not in SCALES:
            raise ValueError(
                f"problem['scale'][{name!r}] = {s!r} is not allowed: one of {list(SCALES)}"
            )
        if s == "log" and low <= 0:
            raise ValueError(
                f"problem['bounds'] for log-scaled {name!r} = {[low, high]} is not allowed: low > 0"
            )
        bounds.append((low, high))
        levels.append(None)
        scale.append(s)
    return Problem(names=names, bounds=tuple(bounds), levels=tuple(levels), scale=tuple(scale))
