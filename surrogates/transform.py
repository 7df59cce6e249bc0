"""Output transforms: the scale on which the GP models an output.

``identity``
    z = y. For stresses and forces, which vary by tens of per cent.
``log10``
    z = log10(min(y, cap)). For fatigue lives, which span decades (a P–S–N
    slope b = 12 turns a 20 % stress change into a factor 9 in life): a GP with a
    stationary kernel fits log life far better than life, and its Gaussian
    error bars become multiplicative factors on life.

Infinite lives (no damaging cycle: the Miner sum is zero) have no logarithm. They
are **capped**: every life above the declared maximum ``cap`` (``inf``
included) is set to ``cap`` before fitting, i.e. treated as "at least cap".
Why a cap and not a censored likelihood: scikit-learn's GP has only a Gaussian
likelihood (a censored/Tobit GP needs approximate inference), and for design
only whether a life exceeds a horizon matters, not by how much. The cap must be
declared by the user as the longest life that still matters (e.g. 100 years);
predictions at or above it read as ">= cap" (see ``GPSurrogate.at_cap``).
Declare it just above the horizon: a cap far above the finite lives puts a step
of several decades into the data that the GP must bend around.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Transform", "KINDS"]

KINDS = ("identity", "log10")


@dataclass(frozen=True)
class Transform:
    """Map between an output's physical values y and the GP's scale z.

    Parameters
    ----------
    kind : str
        ``"identity"`` or ``"log10"``.
    cap : float or None
        For ``log10``: the declared maximum, in the output's units; values above
        it (``inf`` included) are set to it. ``None``: no cap, infinities refused.
    """

    kind: str = "identity"
    cap: float | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"transform = {self.kind!r} is not allowed: one of {list(KINDS)}")
        if self.cap is not None:
            if self.kind != "log10":
                raise ValueError(
                    f"cap = {self.cap!r} is not allowed with transform {self.kind!r}: a cap "
                    "applies to log10 (lives) only"
                )
            if not (math.isfinite(self.cap) and self.cap > 0):
                raise ValueError(f"cap = {self.cap!r} is not allowed: a finite number > 0")

    @property
    def z_cap(self) -> float:
        """The cap on the GP's scale (``inf`` if none)."""
        return math.inf if self.cap is None else math.log10(self.cap)

    def forward(self, y, *, what: str = "y") -> tuple[np.ndarray, np.ndarray]:
        """Transform physical ``y`` to z; returns ``(z, capped)`` with ``capped`` a mask."""
        y = np.asarray(y, dtype=float)
        nan = np.flatnonzero(np.isnan(y))
        if nan.size:
            raise ValueError(
                f"{what} is NaN at row(s) {nan[:5].tolist()} ({nan.size} in all); allowed: "
                "numbers (drop failed samples before fitting)"
            )
        if self.kind == "identity":
            bad = np.flatnonzero(~np.isfinite(y))
            if bad.size:
                raise ValueError(
                    f"{what} = {y[bad[0]]} at row(s) {bad[:5].tolist()} is not allowed with "
                    "transform 'identity': finite numbers (use 'log10' with a cap for lives)"
                )
            return y.copy(), np.zeros(y.shape, bool)
        bad = np.flatnonzero(y <= 0)
        if bad.size:
            raise ValueError(
                f"{what} = {y[bad[0]]} at row(s) {bad[:5].tolist()} is not allowed with "
                "transform 'log10': values > 0"
            )
        capped = y > (math.inf if self.cap is None else self.cap)
        if self.cap is None and np.isinf(y).any():
            raise ValueError(
                f"{what} has {int(np.isinf(y).sum())} infinite value(s); allowed with "
                "transform 'log10' only with a declared cap (the longest life that matters)"
            )
        return np.log10(np.where(capped, self.cap or 1.0, y)), capped

    def inverse(self, z) -> np.ndarray:
        """Physical values at GP-scale ``z`` (quantiles map exactly: the map is monotone)."""
        z = np.asarray(z, dtype=float)
        return 10.0**z if self.kind == "log10" else z

    def to_dict(self) -> dict:
        return {"kind": self.kind, "cap": self.cap}
