"""Structured O-grid of a round bar's cross section with 9-node (Q2) quadrilaterals.

A square core (bulged slightly towards the circle) surrounded by a ring of
``4 n_core`` × ``n_ring`` cells. Nodes are generated on the *fine* lattice (twice
the cell count in every direction), so the mid-side and centre nodes of every
Q2 cell sit exactly on the analytic geometry: boundary nodes lie on the circle.
Angles around the circumference are equally spaced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Section", "o_grid"]

CORE_HALF_WIDTH = 0.55  # core half-width / bar radius, –
CORE_BULGE = 0.25  # blend of the core edge towards a circle, –


@dataclass(frozen=True)
class Section:
    """Cross-section mesh.

    Parameters
    ----------
    points : ndarray, (P, 2)
        Section coordinates ``(a, b)`` of the fine-lattice nodes, m.
    cells : ndarray, (Q, 3, 3)
        Fine node indices of each Q2 cell on its 3×3 lattice, ordered so that
        (first, second) lattice index runs counter-clockwise in ``(a, b)``.
    on_surface : ndarray of bool, (P,)
        True for nodes on the bar surface.
    radius : float
        Bar radius, m.
    """

    points: np.ndarray
    cells: np.ndarray
    on_surface: np.ndarray
    radius: float


def _square_edge(theta: np.ndarray, half: float) -> np.ndarray:
    """Core-edge points in directions ``theta`` (rad): a square of half-width ``half`` (m)
    bulged outwards by blending with the circle through its corners."""
    u = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    square = half * u / np.max(np.abs(u), axis=-1, keepdims=True)
    circle = np.sqrt(2.0) * half * u
    return (1.0 - CORE_BULGE) * square + CORE_BULGE * circle


def o_grid(radius: float, n_core: int, n_ring: int) -> Section:
    """Build the O-grid of a disk of ``radius`` (m).

    Parameters
    ----------
    radius : float
        Bar radius, m.
    n_core : int
        Cells along each side of the core; ``4 n_core`` cells around, –.
    n_ring : int
        Cell layers in the ring, –.
    """
    if n_core < 1 or n_ring < 1:
        raise ValueError(f"n_core = {n_core}, n_ring = {n_ring}: both must be >= 1")
    nf = 2 * n_core  # fine intervals per core side
    half = CORE_HALF_WIDTH * radius
    n_around = 4 * nf  # fine nodes around
    theta = -0.75 * np.pi + 2 * np.pi * np.arange(n_around) / n_around
    edge = _square_edge(theta, half)  # (n_around, 2), counter-clockwise from corner (-,-)

    # core: transfinite (Coons) interpolation of the four edges on an (nf+1)^2 lattice
    bottom = edge[0 : nf + 1]
    right = edge[nf : 2 * nf + 1]
    top = edge[2 * nf : 3 * nf + 1][::-1]
    left = np.concatenate([edge[3 * nf :], edge[:1]])[::-1]
    xi = np.linspace(0.0, 1.0, nf + 1)
    X, Y = np.meshgrid(xi, xi, indexing="ij")  # X along bottom (i), Y along left (j)
    c00, c10, c11, c01 = bottom[0], bottom[-1], top[-1], top[0]
    core = (
        (1 - Y)[..., None] * bottom[:, None, :]
        + Y[..., None] * top[:, None, :]
        + (1 - X)[..., None] * left[None, :, :]
        + X[..., None] * right[None, :, :]
        - ((1 - X) * (1 - Y))[..., None] * c00
        - (X * (1 - Y))[..., None] * c10
        - (X * Y)[..., None] * c11
        - ((1 - X) * Y)[..., None] * c01
    )
    core_id = np.arange((nf + 1) ** 2).reshape(nf + 1, nf + 1)
    points = [core.reshape(-1, 2)]
    # index of the core-edge node for every angular fine index j
    ring0 = np.concatenate(
        [
            core_id[:nf, 0],  # bottom, i = 0..nf-1, j = 0
            core_id[nf, :nf],  # right
            core_id[nf:0:-1, nf],  # top, right to left
            core_id[0, nf:0:-1],  # left, top to bottom
        ]
    )
    nr = 2 * n_ring
    t = np.linspace(0.0, 1.0, nr + 1)[1:]
    circle = radius * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    ring_pts = (1 - t)[:, None, None] * edge[None] + t[:, None, None] * circle[None]
    base = len(points[0])
    points.append(ring_pts.reshape(-1, 2))
    ring_id = np.empty((nr + 1, n_around), dtype=int)
    ring_id[0] = ring0
    ring_id[1:] = base + np.arange(nr * n_around).reshape(nr, n_around)
    pts = np.concatenate(points)

    cells = []
    for i in range(n_core):
        for j in range(n_core):
            cells.append(core_id[2 * i : 2 * i + 3, 2 * j : 2 * j + 3])
    for k in range(4 * n_core):
        cols = np.arange(2 * k, 2 * k + 3) % n_around
        for m in range(n_ring):
            # first lattice index radial (outward), second angular (counter-clockwise)
            cells.append(ring_id[2 * m : 2 * m + 3][:, cols])
    on_surface = np.zeros(len(pts), dtype=bool)
    on_surface[ring_id[nr]] = True
    pts[ring_id[nr]] = circle  # exact
    return Section(pts, np.array(cells), on_surface, radius)
