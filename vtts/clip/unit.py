"""Unit solution of the installed clip: toe stiffness and stress per metre of toe deflection.

All three boundary conditions are linear (spec §2), so one solve with a unit toe
deflection ``δ = 1 m`` gives everything: ``k_toe`` (N/m) and the stress field
``σ_unit`` (Pa/m); the installed/dynamic field is ``σ_unit · δtoe(t)``.

Solutions are cached on disk, keyed by geometry, mesh and material, as ``.npz``
(no pickles) in ``$VTTS_CACHE_DIR`` or ``~/.cache/vtts``. A file is written to
a temporary name in the cache directory and moved into place with
``os.replace`` (atomic on POSIX), so parallel workers racing for the same entry
never see a partial file; the last writer wins with identical content.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vtts.clip.fe import Q2Basis, solve_unit, stiffness_matrix
from vtts.clip.geometry import ClipGeometry
from vtts.clip.mesh import axial_stations, section_counts, sweep
from vtts.clip.stress import nodal_stress, von_mises
from vtts.clip.supports import clip_supports, contact_stations

__all__ = [
    "UnitSolution",
    "unit_solution",
    "solve_clip",
    "cache_dir",
    "cache_key",
    "searchable_intervals",
    "MODEL_VERSION",
]

MODEL_VERSION = 3  # bump when the FE model changes: old cache entries are then ignored
HOT_SPOT_CLEARANCE = 0.75  # hot-spot search: > this × d (along the bar) from every constraint


@dataclass(frozen=True)
class UnitSolution:
    """FE solution of the installed clip per metre of toe deflection.

    Parameters
    ----------
    toe_stiffness : float
        k_toe, toe force per toe deflection, N/m.
    heel_force : float
        Heel (Area 2) reaction per toe deflection, N/m (> 0: pressed on the shoulder).
    points : ndarray, (N, 3)
        Node coordinates, m.
    displacement : ndarray, (N, 3)
        Displacement per toe deflection, m/m.
    stress : ndarray, (N, 6)
        Nodal stress (Voigt xx, yy, zz, yz, xz, xy) per toe deflection, Pa/m.
    von_mises : ndarray, (N,)
        von Mises stress per toe deflection, Pa/m.
    s : ndarray, (N,)
        Arc length of each node's station along the centreline, m.
    on_surface : ndarray of bool, (N,)
        Nodes on the round bar surface.
    searchable : ndarray of bool, (N,)
        Surface nodes farther than ``HOT_SPOT_CLEARANCE · d`` along the bar from
        every constraint (:func:`searchable_intervals`; stresses at the
        idealised supports are not physical).
    constrained : ndarray of bool, (N,)
        Nodes of Areas 1–3 and the leg end face.
    hexahedra : ndarray of int, (M, 8)
        Linear sub-cells (8 per Q2 element, VTK order) for export, –.
    surface_quads : ndarray of int, (F, 4)
        Quadrilaterals of the round surface for plots, –.
    surface_patches : ndarray of int, (P, 3, 3)
        The 3×3 nodes (along the bar, round it) of each Q2 element face on the
        round surface, for interpolation between nodes, –.
    n_dofs : int
        Size of the reduced FE system, –.
    timings : dict
        Wall times of the stages, s.
    key : str
        Cache key of geometry, mesh and material.
    geometry : dict
        The :class:`ClipGeometry` fields, SI.
    hot_spot : dict
        The :func:`vtts.clip.hotspot.find_hot_spot` result, stored so a cached
        model needs no search (SI; empty until computed).
    """

    toe_stiffness: float
    heel_force: float
    points: np.ndarray
    displacement: np.ndarray
    stress: np.ndarray
    von_mises: np.ndarray
    s: np.ndarray
    on_surface: np.ndarray
    searchable: np.ndarray
    constrained: np.ndarray
    hexahedra: np.ndarray
    surface_quads: np.ndarray
    surface_patches: np.ndarray
    n_dofs: int
    timings: dict = field(default_factory=dict)
    key: str = ""
    geometry: dict = field(default_factory=dict)
    hot_spot: dict = field(default_factory=dict)

    @property
    def clip_geometry(self) -> ClipGeometry:
        """The geometry this solution belongs to."""
        return ClipGeometry(**self.geometry)

    # ------------------------------------------------------------- storage
    def save(self, path: str | Path) -> None:
        """Write atomically to ``path`` (.npz, no pickles)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "toe_stiffness": self.toe_stiffness,
            "heel_force": self.heel_force,
            "n_dofs": self.n_dofs,
            "timings": self.timings,
            "key": self.key,
            "geometry": self.geometry,
            "hot_spot": self.hot_spot,
            "model_version": MODEL_VERSION,
        }
        arrays = {
            name: getattr(self, name)
            for name in (
                "points",
                "displacement",
                "stress",
                "von_mises",
                "s",
                "on_surface",
                "searchable",
                "constrained",
                "hexahedra",
                "surface_quads",
                "surface_patches",
            )
        }
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
            os.chmod(tmp, 0o644)  # mkstemp makes 0600; a cache may be shared
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: str | Path) -> UnitSolution:
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k != "meta"}
        meta.pop("model_version", None)
        return cls(**meta, **arrays)


def cache_dir() -> Path:
    """``$VTTS_CACHE_DIR`` if set, else ``~/.cache/vtts``."""
    env = os.environ.get("VTTS_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "vtts"


def cache_key(geometry: ClipGeometry, youngs_modulus: float, poisson_ratio: float) -> str:
    """Hex digest of the model version, every geometry/mesh field and the material."""
    text = f"v{MODEL_VERSION};{geometry.key()};E={youngs_modulus!r};nu={poisson_ratio!r}"
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _check_material(youngs_modulus: float, poisson_ratio: float) -> None:
    from vtts.errors import ScenarioError

    if not (math.isfinite(youngs_modulus) and youngs_modulus > 0):
        raise ScenarioError("material.youngs_modulus", youngs_modulus, "> 0 Pa")
    if not 0 <= poisson_ratio < 0.5:
        raise ScenarioError("material.poisson_ratio", poisson_ratio, "0 <= ν < 0.5")


def solve_clip(geometry: ClipGeometry, youngs_modulus: float, poisson_ratio: float) -> UnitSolution:
    """Mesh, assemble and solve the installed clip for a unit toe deflection (no cache)."""
    geometry.validate()
    _check_material(youngs_modulus, poisson_ratio)
    t = {"start": time.perf_counter()}
    cl = geometry.centreline()
    st = contact_stations(geometry)
    half = geometry.contact_length / 2
    clear = searchable_intervals(geometry)
    breaks = [st["hole_end"], st["heel"] - half, st["heel"] + half, st["toe"] - half]
    breaks += [st["toe"] + half] + [b for iv in clear for b in iv]
    stations = axial_stations(cl, geometry.mesh_size, breaks)
    mesh = sweep(
        cl,
        geometry.bar_radius,
        stations,
        *section_counts(geometry.bar_diameter, geometry.mesh_size),
    )
    supports = clip_supports(geometry, mesh)
    t["mesh"] = time.perf_counter()
    basis = Q2Basis.from_mesh(mesh.skfem())
    K = stiffness_matrix(basis, youngs_modulus, poisson_ratio)
    t["assemble"] = time.perf_counter()
    sol = solve_unit(K, mesh.points, supports.constraints, mesh.band_key)
    t["solve"] = time.perf_counter()
    sigma = nodal_stress(basis, sol.u, youngs_modulus, poisson_ratio)
    t["stress"] = time.perf_counter()

    constrained = np.zeros(mesh.n_nodes, dtype=bool)
    constrained[supports.all_nodes] = True
    inside = [(mesh.s >= a - 1e-12) & (mesh.s <= b + 1e-12) for a, b in clear]
    searchable = mesh.on_surface & np.any(inside, axis=0) & ~constrained
    hexa, quads = _export_cells(mesh)
    faces = mesh.lattice[:, :, 2, :]  # outer face of ring cells (first section index radial)
    patches = faces[mesh.on_surface[faces].all(axis=(1, 2))]
    timings = {
        "mesh": t["mesh"] - t["start"],
        "assemble": t["assemble"] - t["mesh"],
        "solve": t["solve"] - t["assemble"],
        "stress": t["stress"] - t["solve"],
        **{f"solve.{k}": v for k, v in sol.timings.items()},
    }
    from dataclasses import asdict, replace

    from vtts.clip.hotspot import find_hot_spot

    sol = UnitSolution(
        toe_stiffness=sol.reaction,
        heel_force=sol.patch_forces[0],
        points=mesh.points,
        displacement=sol.u.reshape(-1, 3),
        stress=sigma,
        von_mises=von_mises(sigma),
        s=mesh.s,
        on_surface=mesh.on_surface,
        searchable=searchable,
        constrained=constrained,
        hexahedra=hexa,
        surface_quads=quads,
        surface_patches=patches,
        n_dofs=sol.n_dofs,
        timings=timings,
        key=cache_key(geometry, youngs_modulus, poisson_ratio),
        geometry=asdict(geometry),
    )
    hs = find_hot_spot(sol)
    info = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in asdict(hs).items()}
    return replace(sol, hot_spot=info)


def searchable_intervals(geometry: ClipGeometry) -> list[tuple[float, float]]:
    """Arc-length intervals (m) of the bar searched for the hot spot.

    Everything farther than ``HOT_SPOT_CLEARANCE · d`` along the bar from the
    shoulder eye (Area 1), the heel patch and the toe patch. The interval ends are
    mesh stations, so the searched region is the same for every mesh size.
    """
    st = contact_stations(geometry)
    c = HOT_SPOT_CLEARANCE * geometry.bar_diameter
    half = geometry.contact_length / 2
    cuts = [
        (st["hole_end"] + c, st["heel"] - half - c),
        (st["heel"] + half + c, st["toe"] - half - c),
    ]
    return [(a, b) for a, b in cuts if b > a]


def _export_cells(mesh) -> tuple[np.ndarray, np.ndarray]:
    """8 linear sub-hexahedra per Q2 element (VTK order) and the round-surface quads."""
    L = mesh.lattice  # (E, 3, 3, 3): axial, section-1, section-2
    corners = [
        (0, 0, 0),
        (1, 0, 0),
        (1, 1, 0),
        (0, 1, 0),
        (0, 0, 1),
        (1, 0, 1),
        (1, 1, 1),
        (0, 1, 1),
    ]
    hexa = []
    for i in range(2):
        for j in range(2):
            for k in range(2):
                hexa.append(np.stack([L[:, i + a, j + b, k + c] for a, b, c in corners], axis=1))
    hexa = np.concatenate(hexa)
    # surface quads: sub-cell faces whose four nodes all lie on the round surface
    faces = [(0, 3, 7, 4), (1, 2, 6, 5), (0, 1, 5, 4), (3, 2, 6, 7), (0, 1, 2, 3), (4, 5, 6, 7)]
    quads = np.concatenate([hexa[:, list(f)] for f in faces])
    quads = quads[mesh.on_surface[quads].all(axis=1)]
    return hexa, quads


@functools.lru_cache(maxsize=8)
def _load_cached(path: str, mtime_ns: int) -> UnitSolution:
    return UnitSolution.load(path)


def unit_solution(
    geometry: ClipGeometry,
    youngs_modulus: float,
    poisson_ratio: float,
    directory: str | Path | None = None,
    use_cache: bool = True,
) -> UnitSolution:
    """The unit solution, from the disk cache when present (else solved and stored).

    Parameters
    ----------
    geometry : ClipGeometry
        Clip dimensions and mesh size (validated first).
    youngs_modulus, poisson_ratio : float
        E (Pa) and ν (–).
    directory : path, optional
        Cache directory; default :func:`cache_dir`.
    use_cache : bool
        False: always solve, never read or write the cache.
    """
    geometry.validate()
    _check_material(youngs_modulus, poisson_ratio)
    if not use_cache:
        return solve_clip(geometry, youngs_modulus, poisson_ratio)
    path = Path(directory) if directory is not None else cache_dir()
    path = path / f"clip-unit-{cache_key(geometry, youngs_modulus, poisson_ratio)}.npz"
    if path.exists():
        try:
            return _load_cached(str(path), path.stat().st_mtime_ns)
        except (OSError, ValueError, KeyError):
            pass  # unreadable entry: solve again and overwrite
    sol = solve_clip(geometry, youngs_modulus, poisson_ratio)
    sol.save(path)
    return sol
