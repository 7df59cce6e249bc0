"""Structured sweep of the O-grid section along the centreline → 27-node hexahedra.

Every node is placed on the exact geometry ``X(s, a, b) = C(s) + a e1(s) + b e2(s)``
(see :mod:`vtts.clip.centreline`), mid-side and centre nodes included, so the
isoparametric Q2 (``ElementHex2``) map follows the curved bar surface and the
bends.  Stations are placed so that every piece boundary and every boundary-
condition edge (end of the shoulder hole, ends of the heel and toe patches) is a
station: the constrained node sets do not change with the mesh size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtts.clip.centreline import Centreline
from vtts.clip.section import o_grid

__all__ = ["ClipMesh", "sweep", "section_counts", "axial_stations"]

MAX_BEND_ANGLE_PER_ELEMENT = math.pi / 6  # rad: at most 30° of a bend per element


@dataclass(frozen=True)
class ClipMesh:
    """Hexahedral Q2 mesh of the bar, node arrays in scikit-fem's node order.

    Parameters
    ----------
    points : ndarray, (N, 3)
        Node coordinates, m.
    s : ndarray, (N,)
        Arc length of each node's station along the centreline, m.
    ab : ndarray, (N, 2)
        Section coordinates ``(a, b)`` of each node in the frame ``(e1, e2)``, m.
    on_surface : ndarray of bool, (N,)
        True for nodes on the bar surface (the round face, not the end faces).
    band_key : ndarray of int, (N,)
        Position of each node in station-by-station order (fine station × nodes
        per section + section index): sorting by it makes the stiffness banded.
    t27 : ndarray of int, (27, E)
        Element connectivity in ``MeshHex2`` order.
    lattice : ndarray of int, (E, 3, 3, 3)
        Node indices of each element on its (axial, section, section) lattice.
    radius : float
        Bar radius, m.
    centreline : Centreline
        The swept centreline.
    """

    points: np.ndarray
    s: np.ndarray
    ab: np.ndarray
    on_surface: np.ndarray
    band_key: np.ndarray
    t27: np.ndarray
    lattice: np.ndarray
    radius: float
    centreline: Centreline

    @property
    def n_nodes(self) -> int:
        """Number of nodes, –."""
        return len(self.points)

    @property
    def n_elements(self) -> int:
        """Number of hexahedra, –."""
        return self.t27.shape[1]

    def skfem(self):
        """The ``skfem.MeshHex2`` of this mesh (same node numbering)."""
        from skfem import MeshHex2

        # nodes are already numbered the scikit-fem way (see sweep): this is a no-op reorder
        return MeshHex2(doflocs=self.points.T.copy(), t=self.t27.copy())


def section_counts(bar_diameter: float, mesh_size: float) -> tuple[int, int]:
    """Cells per core side and ring layers for a target element size (m).

    ``4 n_core`` cells around the circumference ``π d`` (at least 8) and ring
    layers of about the element size (the ring, ≈ 0.4 r thick, is one layer
    down to h ≈ 2.6 mm for a 20 mm bar: quadratic elements resolve the linear
    bending gradient across it exactly).
    """
    n_core = max(2, round(math.pi * bar_diameter / (4 * mesh_size)))
    ring = 0.39 * bar_diameter / 2
    n_ring = max(1, round(ring / mesh_size))
    return n_core, n_ring


def axial_stations(
    centreline: Centreline, mesh_size: float, breakpoints: list[float]
) -> np.ndarray:
    """Element end stations along the centreline, m.

    Every piece boundary and every ``breakpoint`` (m) is a station; each interval
    between them gets ``ceil(L / mesh_size)`` elements, and bends at least one
    element per ``MAX_BEND_ANGLE_PER_ELEMENT``.
    """
    cuts = {0.0, centreline.length}
    cuts.update(p.s0 for p in centreline.pieces)
    cuts.update(float(b) for b in breakpoints if 0 < b < centreline.length)
    cuts = np.array(sorted(cuts))
    cuts = cuts[np.concatenate([[True], np.diff(cuts) > 1e-9])]
    out = [cuts[0]]
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        n = math.ceil((b - a) / mesh_size - 1e-9)
        piece = centreline.pieces[int(centreline.piece_index(np.array([0.5 * (a + b)]))[0])]
        if piece.is_bend:
            n = max(n, math.ceil((b - a) / piece.radius / MAX_BEND_ANGLE_PER_ELEMENT - 1e-9))
        out.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(out)


def sweep(
    centreline: Centreline,
    radius: float,
    stations: np.ndarray,
    n_core: int,
    n_ring: int,
) -> ClipMesh:
    """Sweep the O-grid section along ``centreline`` through element ``stations``.

    Parameters
    ----------
    centreline : Centreline
        Bar axis.
    radius : float
        Bar radius, m.
    stations : ndarray, (n + 1,)
        Arc lengths of the element ends, m, increasing.
    n_core, n_ring : int
        Section resolution (see :func:`vtts.clip.section.o_grid`).
    """
    from skfem import ElementHex2, MeshHex2

    sec = o_grid(radius, n_core, n_ring)
    P = len(sec.points)
    fine_s = np.empty(2 * len(stations) - 1)
    fine_s[0::2] = stations
    fine_s[1::2] = 0.5 * (stations[:-1] + stations[1:])
    C, _, e1, e2 = centreline.evaluate(fine_s)
    a, b = sec.points[:, 0], sec.points[:, 1]
    pts = C[:, None, :] + a[None, :, None] * e1[:, None, :] + b[None, :, None] * e2[:, None, :]
    pts = pts.reshape(-1, 3)
    node_s = np.repeat(fine_s, P)
    node_ab = np.tile(sec.points, (len(fine_s), 1))
    surface = np.tile(sec.on_surface, len(fine_s))

    n_ax = len(stations) - 1
    k = np.arange(n_ax)[:, None, None, None, None]  # axial element
    i = np.arange(3)[None, None, :, None, None]  # axial lattice offset
    cells = sec.cells[None, :, None, :, :]  # (1, Q, 1, 3, 3)
    lattice = ((2 * k + i) * P + cells).reshape(-1, 3, 3, 3)  # (E, 3, 3, 3)

    ref = np.rint(2 * ElementHex2.doflocs).astype(int)  # (27, 3) lattice offsets of local dofs
    t27_orig = lattice[:, ref[:, 0], ref[:, 1], ref[:, 2]].T  # (27, E)

    # let scikit-fem number the nodes (vertices first, then edges, facets, interiors)
    m = MeshHex2(doflocs=pts.T, t=t27_orig)
    M = 8
    uniq = np.unique(t27_orig[:M])
    orig_of_new = np.empty(m.doflocs.shape[1], dtype=int)
    orig_of_new[: len(uniq)] = uniq
    orig_of_new[m.dofs.element_dofs[M:].ravel("F")] = t27_orig[M:].ravel("F")
    new_of_orig = np.empty_like(orig_of_new)
    new_of_orig[orig_of_new] = np.arange(len(orig_of_new))
    if not np.allclose(m.doflocs.T, pts[orig_of_new]):
        raise RuntimeError("node renumbering of the Q2 mesh is inconsistent")
    return ClipMesh(
        points=pts[orig_of_new],
        s=node_s[orig_of_new],
        ab=node_ab[orig_of_new],
        on_surface=surface[orig_of_new],
        band_key=orig_of_new,
        t27=np.vstack([m.t, m.dofs.element_dofs[M:]]),
        lattice=new_of_orig[lattice],
        radius=radius,
        centreline=centreline,
    )
