"""Track layout: fasteners, labels, slabs and isolators of a list of sections (spec §1.2).

Track coordinate ``x`` runs from 0 at the start of the first listed section.
The vehicle always moves in +s, the *running* coordinate: ``s = x`` for
``"FST->MRT"`` and ``s = L − x`` for ``"MRT->FST"``. A section of length
``n·a`` carries fasteners at ``(i + 1/2)·a`` from its start. Fasteners are
labelled by distance from the transition line (end of the first section):
``FL1, FL2, …`` before it in list order, ``FR1, FR2, …`` after it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtts.errors import ScenarioError
from vtts.scenario import Scenario

__all__ = ["TrackLayout", "build_layout", "fastener_labels"]


@dataclass(frozen=True)
class TrackLayout:
    """Positions and properties of every fastener, slab and isolator.

    Attributes
    ----------
    length : float
        Rail length L, m.
    x : ndarray, shape (N,)
        Fastener positions, track coordinate, m.
    s : ndarray, shape (N,)
        Fastener positions, running coordinate, m.
    stiffness, damping : ndarray, shape (N,)
        kf (N/m) and cf (N·s/m) of each fastener.
    slab_of : ndarray of int, shape (N,)
        Index of the slab under each fastener, −1 on MRT.
    slab_start : ndarray, shape (n_slabs,)
        Track coordinate of each slab's start, m.
    slab_length : float
        Ls, m.
    isolator_xi : ndarray, shape (n_iso,)
        Isolator positions from a slab's start, m.
    labels : dict of str to int
        Fastener label (``FL1``…, ``FR1``…) → index into the arrays.
    transition_x : float
        Track coordinate of the transition line, m.
    """

    length: float
    x: np.ndarray
    s: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    slab_of: np.ndarray
    slab_start: np.ndarray
    slab_length: float
    isolator_xi: np.ndarray
    labels: dict
    transition_x: float

    @property
    def n_fasteners(self) -> int:
        """N, –."""
        return len(self.x)

    @property
    def n_slabs(self) -> int:
        """Number of floating slabs, –."""
        return len(self.slab_start)

    def slab_xi(self) -> np.ndarray:
        """Position of each FST fastener from its slab's start (nan on MRT), m."""
        xi = np.full(self.n_fasteners, np.nan)
        on = self.slab_of >= 0
        xi[on] = self.x[on] - self.slab_start[self.slab_of[on]]
        return xi


def fastener_labels(n_before: int, n_after: int, n_per_side: int, first_after: int) -> dict:
    """Labels FL1… (counting back from the line) and FR1… (counting on from it).

    ``first_after`` is the index of the first fastener after the line.
    """
    labels = {f"FL{i}": first_after - i for i in range(1, min(n_per_side, n_before) + 1)}
    labels.update({f"FR{i}": first_after + i - 1 for i in range(1, min(n_per_side, n_after) + 1)})
    return labels


def build_layout(sc: Scenario) -> TrackLayout:
    """Lay out every fastener, slab and isolator of ``sc.track``."""
    a = sc.fastener.spacing
    xs, kf, cf, slab_of, slab_start = [], [], [], [], []
    start = 0.0
    counts = []
    for sec in sc.track:
        n = round(sec.length / a)
        counts.append(n)
        x = start + (np.arange(n) + 0.5) * a
        xs.append(x)
        kf.append(np.full(n, sec.fastener_stiffness or sc.fastener.stiffness))
        damping = sec.fastener_damping if sec.fastener_damping is not None else sc.fastener.damping
        cf.append(np.full(n, damping))
        if sec.kind == "FST":
            n_slabs = round(sec.length / sc.slab.length)
            first = len(slab_start)
            slab_start.extend(start + np.arange(n_slabs) * sc.slab.length)
            idx = np.minimum(((x - start) // sc.slab.length).astype(int), n_slabs - 1)
            slab_of.append(first + idx)
        else:
            slab_of.append(np.full(n, -1))
        start += sec.length
    x = np.concatenate(xs)
    length = start
    n_side = sc.output.fasteners_per_side
    if n_side > min(counts[0], counts[1]):
        raise ScenarioError(
            "output.fasteners_per_side",
            n_side,
            f"at most the fasteners on the first two sections ({min(counts[0], counts[1])})",
        )
    n_iso = round(sc.slab.length / sc.slab.support_spacing)
    return TrackLayout(
        length=length,
        x=x,
        s=x.copy() if sc.direction == "FST->MRT" else length - x,
        stiffness=np.concatenate(kf),
        damping=np.concatenate(cf),
        slab_of=np.concatenate(slab_of).astype(np.int64),
        slab_start=np.asarray(slab_start, float),
        slab_length=sc.slab.length,
        isolator_xi=(np.arange(n_iso) + 0.5) * sc.slab.support_spacing,
        labels=fastener_labels(counts[0], counts[1], n_side, counts[0]),
        transition_x=sc.transition_x,
    )
