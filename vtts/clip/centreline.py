"""Straight–bend–straight centreline of a bent round bar.

The centreline is a 3D polyline whose interior corners are rounded by tangent
circular arcs, the description a bar-bending machine works from: for a corner
``P_i`` with incoming unit direction ``a``, outgoing ``b`` and turning angle
``θ = arccos(a·b)``, the arc of radius ``R`` starts ``R tan(θ/2)`` before the
vertex and ends as far after it; its centre lies on the bisector.

Cross sections are carried along the centreline by a rotation-minimising frame
``(t, e1, e2)``: constant on a straight, rotated about the bend axis on an arc
(exact for these planar pieces).  A point of the bar is
``X(s, a, b) = C(s) + a e1(s) + b e2(s)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Piece", "Centreline", "rounded_polyline", "rotate"]

MIN_PIECE = 1e-9  # straights shorter than this (m) are dropped: bends meet tangentially


def rotate(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (..., 3) about unit ``axis`` (3,) by ``angle`` (...) rad (Rodrigues)."""
    angle = np.asarray(angle, dtype=float)[..., None]
    c, s = np.cos(angle), np.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * (v @ axis)[..., None] * (1.0 - c)


@dataclass(frozen=True)
class Piece:
    """One straight or circular arc of the centreline.

    Parameters
    ----------
    name : str
        Name in words, e.g. ``"rear arch, bend 1"``.
    part : str
        Clip part the piece belongs to (``"centre leg"``, ``"rear arch"``, ...).
    s0 : float
        Arc length at the start of the piece, m.
    length : float
        Arc length of the piece, m.
    start : tuple of float
        Start point, m.
    tangent : tuple of float
        Unit tangent at the start, –.
    radius : float
        Bend radius of the centreline, m; ``inf`` for a straight.
    axis : tuple of float or None
        Unit axis about which the tangent turns (arcs only), –.
    """

    name: str
    part: str
    s0: float
    length: float
    start: tuple[float, float, float]
    tangent: tuple[float, float, float]
    radius: float
    axis: tuple[float, float, float] | None = None

    @property
    def is_bend(self) -> bool:
        """True for a circular arc."""
        return math.isfinite(self.radius)

    @property
    def angle(self) -> float:
        """Turning angle of the piece, rad (0 for a straight)."""
        return self.length / self.radius if self.is_bend else 0.0

    @property
    def centre(self) -> np.ndarray | None:
        """Centre of the arc, m (None for a straight)."""
        if not self.is_bend:
            return None
        t, ax = np.asarray(self.tangent), np.asarray(self.axis)
        return np.asarray(self.start) + self.radius * np.cross(ax, t)

    def point_tangent(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points and unit tangents at local arc lengths ``u`` (n,), m → (n, 3), (n, 3)."""
        u = np.asarray(u, dtype=float)
        p0, t0 = np.asarray(self.start), np.asarray(self.tangent)
        if not self.is_bend:
            return p0 + u[:, None] * t0, np.broadcast_to(t0, (len(u), 3)).copy()
        ax = np.asarray(self.axis)
        c = self.centre
        phi = u / self.radius
        r0 = np.broadcast_to(p0 - c, (len(u), 3))
        return c + rotate(r0, ax, phi), rotate(np.broadcast_to(t0, (len(u), 3)), ax, phi)


@dataclass(frozen=True)
class Centreline:
    """A chain of pieces with a rotation-minimising section frame.

    Parameters
    ----------
    pieces : tuple of Piece
        Pieces in order along the bar.
    e1_start : tuple of float
        First section axis at ``s = 0`` (unit, normal to the start tangent), –.
    """

    pieces: tuple[Piece, ...]
    e1_start: tuple[float, float, float]

    @property
    def length(self) -> float:
        """Developed length of the bar, m."""
        last = self.pieces[-1]
        return last.s0 + last.length

    def piece_index(self, s: np.ndarray) -> np.ndarray:
        """Index of the piece containing each arc length ``s`` (n,), m."""
        starts = np.array([p.s0 for p in self.pieces])
        return np.clip(np.searchsorted(starts, np.asarray(s), side="right") - 1, 0, None)

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """Centreline point, tangent and section axes at arc lengths ``s`` (n,), m.

        Returns
        -------
        C, t, e1, e2 : ndarray, each (n, 3)
            Point (m) and the right-handed unit frame ``t = e1 × e2``.
        """
        s = np.asarray(s, dtype=float)
        C = np.empty((len(s), 3))
        t = np.empty((len(s), 3))
        e1 = np.empty((len(s), 3))
        idx = self.piece_index(s)
        frame = np.asarray(self.e1_start, dtype=float)
        for k, p in enumerate(self.pieces):
            sel = idx == k
            u = np.clip(s[sel] - p.s0, 0.0, p.length)
            C[sel], t[sel] = p.point_tangent(u)
            if p.is_bend:
                ax = np.asarray(p.axis)
                e1[sel] = rotate(np.broadcast_to(frame, (len(u), 3)), ax, u / p.radius)
                frame = rotate(frame, ax, p.angle)
            else:
                e1[sel] = frame
        e2 = np.cross(t, e1)
        return C, t, e1, e2


def rounded_polyline(
    vertices: np.ndarray,
    radii: list[float],
    straight_names: list[tuple[str, str]],
    bend_names: list[tuple[str, str]],
    e1_start: tuple[float, float, float],
    min_straight: float = 0.0,
) -> Centreline:
    """Round the interior corners of a polyline with tangent arcs.

    Parameters
    ----------
    vertices : ndarray, (n, 3)
        Polyline vertices ``P0 … P(n-1)``, m.
    radii : list of float
        Bend radius at each interior vertex ``P1 … P(n-2)``, m.
    straight_names, bend_names : list of (name, part)
        Words for the ``n - 1`` straights and ``n - 2`` bends.
    e1_start : tuple of float
        First section axis at the start, –.
    min_straight : float
        Smallest admissible straight between two bends, m.

    Raises
    ------
    ValueError
        If two neighbouring bends overlap (a straight comes out shorter than
        ``min_straight``) or a corner is degenerate.
    """
    P = np.asarray(vertices, dtype=float)
    if len(radii) != len(P) - 2:
        raise ValueError(f"need {len(P) - 2} radii for {len(P)} vertices, got {len(radii)}")
    seg = np.diff(P, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    if np.any(seg_len <= 0):
        raise ValueError("two consecutive centreline vertices coincide")
    d = seg / seg_len[:, None]
    tang = np.zeros(len(P))  # tangent length at each vertex
    turn = np.zeros(len(P))
    for i in range(1, len(P) - 1):
        turn[i] = math.acos(float(np.clip(d[i - 1] @ d[i], -1.0, 1.0)))
        if turn[i] < 1e-9 or turn[i] > math.pi - 1e-6:
            raise ValueError(f"corner {i} of the centreline is straight or folds back")
        tang[i] = radii[i - 1] * math.tan(turn[i] / 2)
    pieces: list[Piece] = []
    s = 0.0
    for i in range(len(P) - 1):
        L = seg_len[i] - tang[i] - tang[i + 1]
        name, part = straight_names[i]
        if L < min_straight - 1e-12:
            raise ValueError(
                f"the straight '{name}' is {L * 1e3:.2f} mm long (need >= "
                f"{min_straight * 1e3:.2f} mm): the neighbouring bends overlap"
            )
        start = P[i] + tang[i] * d[i]
        if L > MIN_PIECE:
            pieces.append(Piece(name, part, s, L, tuple(start), tuple(d[i]), math.inf))
            s += L
        if i + 1 < len(P) - 1:
            R = radii[i]
            ax = np.cross(d[i], d[i + 1])
            ax /= np.linalg.norm(ax)
            bname, bpart = bend_names[i]
            arc_start = P[i + 1] - tang[i + 1] * d[i]
            L_arc = R * turn[i + 1]
            pieces.append(
                Piece(bname, bpart, s, L_arc, tuple(arc_start), tuple(d[i]), R, tuple(ax))
            )
            s += L_arc
    return Centreline(tuple(pieces), tuple(float(v) for v in e1_start))
