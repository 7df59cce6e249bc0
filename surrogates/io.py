"""Save and load a fitted surrogate as JSON + npz, never pickle.

Engineers pass surrogate files around; loading one must never run code. A
surrogate is stored as two files with a common stem:

``<stem>.json``
    metadata: problem (names, bounds, levels, scales), transform (and cap),
    settings, kernel hyperparameter values, the SHA-256 of the training data,
    leave-one-out quality, reference predictions, library versions, and a
    SHA-256 of the document itself.
``<stem>.npz``
    the training data only: ``X`` (n, d) float64 (physical values, level codes
    for categoricals) and ``y`` (n,) float64, read with ``allow_pickle=False``.

Loading rebuilds the GP from data and hyperparameters (no optimiser, so the
same bits on the same libraries) and refuses, with ``ValueError``, a file whose
document or data hash does not match, whose arrays are not plain float64, or
whose rebuilt predictions differ from the recorded ones. The hashes detect
accidental or naive edits; they are not a signature against a deliberate forger,
but nothing in the files is ever executed either way. Different library
versions only warn.
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
import warnings
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from surrogates.gp import GPSurrogate
from surrogates.problem import as_problem

__all__ = ["load_surrogate", "save_surrogate", "surrogate_paths"]

FORMAT = "surrogates.GPSurrogate"
FORMAT_VERSION = 1
_KEYS = {
    "format",
    "format_version",
    "problem",
    "transform",
    "settings",
    "kernel",
    "feature_names",
    "training",
    "quality",
    "check",
    "versions",
    "sha256",
}
_SETTINGS = {
    "nu",
    "n_restarts",
    "random_state",
    "length_scale_bounds",
    "noise_bounds",
    "q2_threshold",
    "extrapolation",
}
_N_CHECK = 8


def surrogate_paths(path) -> tuple[Path, Path]:
    """The ``(.json, .npz)`` pair for a stem (a given ``.json``/``.npz`` suffix is dropped)."""
    path = Path(path)
    if path.suffix in (".json", ".npz"):
        path = path.with_suffix("")
    return path.with_name(path.name + ".json"), path.with_name(path.name + ".npz")


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for dist in ("numpy", "scipy", "scikit-learn", "SALib"):
        out[dist] = metadata.version(dist)
    return out


def _nu_to_json(nu):
    return "inf" if isinstance(nu, float) and math.isinf(nu) else nu


def _nu_from_json(nu):
    return math.inf if nu == "inf" else nu


def _digest(doc: dict) -> str:
    body = {k: v for k, v in doc.items() if k != "sha256"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def save_surrogate(model, path) -> tuple[Path, Path]:
    """Write ``model`` to ``<stem>.json`` and ``<stem>.npz``; returns both paths."""
    if not hasattr(model, "gpr_"):
        raise ValueError("model is not fitted: call fit(X, y) before saving")
    json_path, npz_path = surrogate_paths(path)
    json_path.parent.mkdir(parents=True, exist_ok=True)
    X, y = model.X_train_, model.y_train_
    n_check = min(_N_CHECK, len(y))
    amp, ls, noise = model.hyperparameter_values_
    doc = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "problem": model.problem_.to_dict(),
        "transform": model.transform_.to_dict(),
        "settings": {
            "nu": _nu_to_json(model.nu if model.nu == "select" else float(model.nu)),
            "n_restarts": model.n_restarts,
            "random_state": model.random_state,
            "length_scale_bounds": list(model.length_scale_bounds),
            "noise_bounds": list(model.noise_bounds),
            "q2_threshold": model.q2_threshold,
            "extrapolation": model.extrapolation,
        },
        "kernel": {
            "nu": _nu_to_json(float(model.nu_)),
            "constant_value": amp,
            "length_scale": list(ls),
            "noise_level": noise,
        },
        "feature_names": list(model.feature_names_),
        "training": {"n": len(y), "sha256": model.data_hash_, "npz": npz_path.name},
        "quality": {
            "q2_loo": model.q2_loo_,
            "rmse_loo": model.rmse_loo_,
            "coverage_loo": model.coverage_loo_,
            "adequate": model.adequate_,
            "n_capped": model.n_capped_,
            "at_bounds": list(model.at_bounds_),
        },
        "check": {"z_pred": model._posterior_n(model.F_train_[:n_check]).tolist()},
        "versions": _versions(),
    }
    doc["sha256"] = _digest(doc)
    np.savez(npz_path, X=X, y=y)
    json_path.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return json_path, npz_path


def _refuse(json_path, why):
    raise ValueError(f"surrogate file {json_path} refused: {why}")


def _reject_constant(name):
    raise ValueError(f"non-standard JSON constant {name}")


def load_surrogate(path) -> GPSurrogate:
    """Read a surrogate written by ``save_surrogate``; nothing in it is executed.

    Raises
    ------
    ValueError
        If either file is malformed, edited (hash mismatch), holds pickled
        objects, or rebuilds to different predictions.
    """
    json_path, npz_path = surrogate_paths(path)
    try:
        doc = json.loads(json_path.read_text(), parse_constant=_reject_constant)
    except (OSError, ValueError) as exc:
        _refuse(json_path, f"cannot read JSON ({exc})")
    if not isinstance(doc, dict) or set(doc) != _KEYS:
        _refuse(json_path, f"keys are not {sorted(_KEYS)}")
    if doc["format"] != FORMAT or doc["format_version"] != FORMAT_VERSION:
        _refuse(
            json_path,
            f"format {doc['format']!r} v{doc['format_version']!r} is not "
            f"{FORMAT!r} v{FORMAT_VERSION}",
        )
    if doc["sha256"] != _digest(doc):
        _refuse(json_path, "its SHA-256 does not match its content (the file was edited)")
    try:
        with np.load(npz_path, allow_pickle=False) as data:
            if set(data.files) != {"X", "y"}:
                _refuse(json_path, f"{npz_path.name} holds {sorted(data.files)}, not ['X', 'y']")
            X, y = data["X"], data["y"]
    except ValueError as exc:
        if "refused" in str(exc):
            raise
        _refuse(json_path, f"{npz_path.name} is not plain numeric data ({exc})")
    except OSError as exc:
        _refuse(json_path, f"cannot read {npz_path.name} ({exc})")
    problem = as_problem(doc["problem"])
    n = doc["training"]["n"]
    if (
        X.dtype != np.float64
        or y.dtype != np.float64
        or X.shape != (n, problem.dimension)
        or y.shape != (n,)
    ):
        _refuse(
            json_path,
            f"arrays X {X.dtype}{X.shape}, y {y.dtype}{y.shape} are not float64 "
            f"({n}, {problem.dimension}) and ({n},)",
        )
    settings = doc["settings"]
    if set(settings) != _SETTINGS:
        _refuse(json_path, f"settings keys are not {sorted(_SETTINGS)}")
    transform = doc["transform"]
    model = GPSurrogate(
        problem.to_dict(),
        transform=transform["kind"],
        cap=transform["cap"],
        nu=_nu_from_json(settings["nu"]),
        n_restarts=settings["n_restarts"],
        random_state=settings["random_state"],
        length_scale_bounds=tuple(settings["length_scale_bounds"]),
        noise_bounds=tuple(settings["noise_bounds"]),
        q2_threshold=settings["q2_threshold"],
        extrapolation=settings["extrapolation"],
    )
    frame = {}
    for i, name in enumerate(problem.names):
        lv = problem.levels[i]
        if lv is None:
            frame[name] = X[:, i]
        else:
            codes = X[:, i]
            if not np.all(np.isin(codes, np.arange(len(lv)))):
                _refuse(json_path, f"level codes of {name!r} are not in 0..{len(lv) - 1}")
            frame[name] = np.asarray(lv, dtype=object)[codes.astype(int)]
    kernel = doc["kernel"]
    values = (kernel["constant_value"], kernel["length_scale"], kernel["noise_level"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the fit-time warnings were given at fit time
        model._set_state(pd.DataFrame(frame), y, _nu_from_json(kernel["nu"]), values)
    if model.data_hash_ != doc["training"]["sha256"]:
        _refuse(json_path, "the training data do not match the SHA-256 recorded at fit")
    check = np.asarray(doc["check"]["z_pred"], float)
    rebuilt = model._posterior_n(model.F_train_[: len(check)])
    if not np.allclose(rebuilt, check, rtol=1e-8, atol=1e-8):
        _refuse(json_path, "the rebuilt GP does not reproduce the recorded predictions")
    versions = _versions()
    if versions != doc["versions"]:
        diff = {
            k: (doc["versions"].get(k), v)
            for k, v in versions.items()
            if doc["versions"].get(k) != v
        }
        warnings.warn(
            f"surrogate {json_path} was saved with other library versions (saved, now): {diff}",
            UserWarning,
            stacklevel=2,
        )
    return model
