"""The hot spot of the unit field and its location in words.

The stress history of a clip is a scalar times the unit field,
``σ(x, t) = σ_unit(x) δtoe(t)``, so the node of largest von Mises stress over
any history with ``δtoe ≥ 0`` is the node of largest ``vm_unit``: one hot spot
for every clip and every instant. Only surface nodes away from the constraints
are searched (:attr:`UnitSolution.searchable`): stresses at a constrained node
are an artefact of the idealised support, not a result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtts.clip.centreline import Centreline
from vtts.clip.stress import principal
from vtts.clip.unit import UnitSolution

__all__ = ["HotSpot", "find_hot_spot", "describe"]

SIDE_COSINE = math.cos(math.radians(60))  # within 60° of a direction counts as that side


@dataclass(frozen=True)
class HotSpot:
    """Location and unit stresses of the hot spot.

    Parameters
    ----------
    node : int
        Node index in the unit solution, –.
    point : ndarray, (3,)
        Coordinates, m.
    von_mises_unit : float
        von Mises stress per toe deflection, Pa/m.
    principal_unit : ndarray, (3,)
        Principal stresses σ1 ≥ σ2 ≥ σ3 per toe deflection, Pa/m.
    piece : str
        Centreline piece, e.g. ``"rear arch, bend 2"``.
    part : str
        Clip part, e.g. ``"rear arch"``.
    side : str
        Side of the bar, e.g. ``"inner side"`` of a bend or ``"underside"``.
    """

    node: int
    point: np.ndarray
    von_mises_unit: float
    principal_unit: np.ndarray
    piece: str
    part: str
    side: str

    @property
    def words(self) -> str:
        """``"<part>, <side>"``, e.g. ``"rear arch, inner side"``."""
        return f"{self.part}, {self.side}"


def describe(centreline: Centreline, point: np.ndarray, s: float) -> tuple[str, str, str]:
    """Piece, part and side of the bar surface point ``point`` (m) at arc length ``s`` (m)."""
    k = int(centreline.piece_index(np.array([s]))[0])
    piece = centreline.pieces[k]
    C, t, _, _ = centreline.evaluate(np.array([s]))
    r = np.asarray(point) - C[0]
    r -= (r @ t[0]) * t[0]
    n = r / np.linalg.norm(r)
    if piece.is_bend:
        inward = piece.centre - C[0]
        inward -= (inward @ t[0]) * t[0]
        c = float(n @ inward / np.linalg.norm(inward))
        if c >= SIDE_COSINE:
            return piece.name, piece.part, "inner side"
        if c <= -SIDE_COSINE:
            return piece.name, piece.part, "outer side"
    sides = {
        "top": (0, 0, 1),
        "underside": (0, 0, -1),
        "rail side": (0, 1, 0),
        "field side": (0, -1, 0),
        "rear face": (1, 0, 0),
        "front face": (-1, 0, 0),
    }
    side = max(sides, key=lambda name: float(n @ np.array(sides[name])))
    return piece.name, piece.part, side


def find_hot_spot(unit: UnitSolution) -> HotSpot:
    """Node of largest unit von Mises stress among :attr:`UnitSolution.searchable` nodes."""
    if not unit.searchable.any():
        raise ValueError("no surface node lies clear of the constraints: mesh or patches too large")
    vm = np.where(unit.searchable, unit.von_mises, -np.inf)
    i = int(np.argmax(vm))
    cl = unit.clip_geometry.centreline()
    piece, part, side = describe(cl, unit.points[i], float(unit.s[i]))
    return HotSpot(
        node=i,
        point=unit.points[i].copy(),
        von_mises_unit=float(unit.von_mises[i]),
        principal_unit=principal(unit.stress[i]),
        piece=piece,
        part=part,
        side=side,
    )
