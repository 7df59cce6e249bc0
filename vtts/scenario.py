"""One scenario of the global–local chain: every input, frozen, in SI units.

``Scenario()`` is the seed paper's case (120 km/h, FST->MRT) with the defaults of
spec §4. Values marked [est] are representative estimates, not the paper's own
numbers (its Tables 1–4 are missing from our copy); all are replaceable.

Half-vehicle convention (spec §1): the 2D model carries one rail and half of the
car. Vehicle masses and inertias are given for the *whole* car and halved by the
model; suspension stiffness and damping are given *per side* (per axle box, per
air spring) and are not halved; slab mass and bending stiffness are given for the
whole slab and halved; isolator values are per rail line and not halved.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
import typing
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path

import tomli_w

from vtts.clip.geometry import ClipGeometry
from vtts.errors import ScenarioError

__all__ = [
    "Vehicle",
    "Rail",
    "Fastener",
    "Section",
    "Slab",
    "Contact",
    "RandomIrregularity",
    "ProfileIrregularity",
    "Solver",
    "Output",
    "Clip",
    "Material",
    "Fatigue",
    "Traffic",
    "Transition",
    "Scenario",
    "DIRECTIONS",
]

DIRECTIONS = ("FST->MRT", "MRT->FST")
SPECTRA = ("american5", "american6", "german_low", "german_high")


@dataclass(frozen=True)
class Vehicle:
    """Type-A metro car (whole-car masses; per-side suspension values).

    Parameters
    ----------
    carbody_mass : float
        Carbody mass Mc, kg. [est] 46 000.
    carbody_pitch_inertia : float
        Carbody pitch inertia Jc, kg·m². [est]
    bogie_mass : float
        Bogie frame mass Mt (one bogie), kg. [est]
    bogie_pitch_inertia : float
        Bogie frame pitch inertia Jt, kg·m². [est]
    wheelset_mass : float
        Wheelset mass Mw, kg. [est]
    primary_stiffness : float
        Primary vertical stiffness Kpz per axle box, N/m. [est]
    primary_damping : float
        Primary vertical damping Cpz per axle box, N·s/m. [est]
    secondary_stiffness : float
        Secondary vertical stiffness Ksz per air spring, N/m. [est]
    secondary_damping : float
        Secondary vertical damping Csz per air spring, N·s/m. [est]
    half_bogie_spacing : float
        lc, half the distance between bogie centres, m.
    half_wheelbase : float
        lt, half the bogie wheelbase, m.
    wheel_radius : float
        Wheel rolling radius R, m.
    """

    carbody_mass: float = 46_000.0
    carbody_pitch_inertia: float = 1.85e6
    bogie_mass: float = 3_400.0
    bogie_pitch_inertia: float = 2_400.0
    wheelset_mass: float = 1_900.0
    primary_stiffness: float = 1.4e6
    primary_damping: float = 1.5e4
    secondary_stiffness: float = 0.45e6
    secondary_damping: float = 2.5e4
    half_bogie_spacing: float = 7.85
    half_wheelbase: float = 1.25
    wheel_radius: float = 0.42

    @property
    def static_wheel_load(self) -> float:
        """Static wheel load (Mc + 2 Mt + 4 Mw) g / 8, N."""
        return (self.carbody_mass + 2 * self.bogie_mass + 4 * self.wheelset_mass) * G / 8


@dataclass(frozen=True)
class Rail:
    """Rail as a simply supported Euler–Bernoulli beam (CHN60 defaults).

    Parameters
    ----------
    bending_stiffness : float
        EI, N·m² (2.059e11 Pa × 3.217e-5 m⁴).
    mass_per_length : float
        mr, kg/m.
    n_modes : int
        NM, number of sine modes. 0 = automatic: one mode per fastener bay
        (NM = L / a), chosen from the mode-convergence study.
    damping_ratio : float
        Modal damping ratio of every rail mode, –.
    """

    bending_stiffness: float = 2.059e11 * 3.217e-5
    mass_per_length: float = 60.64
    n_modes: int = 0
    damping_ratio: float = 0.0


@dataclass(frozen=True)
class Fastener:
    """Rail fastener (pad + clips), the default for every section.

    Parameters
    ----------
    stiffness : float
        kf, vertical stiffness, N/m. [est]
    damping : float
        cf, vertical damping, N·s/m. [est]
    spacing : float
        a, fastener spacing, m.
    seat : str
        ``"linear"`` (the paper's spring–damper, can go into tension) or
        ``"preloaded"`` (pad preloaded by two clips, separates under uplift).
    """

    stiffness: float = 40e6
    damping: float = 5.0e4
    spacing: float = 0.6
    seat: str = "linear"


@dataclass(frozen=True)
class Section:
    """One track section, listed in track order.

    Parameters
    ----------
    kind : str
        ``"MRT"`` (monolithic roadbed, rigid base) or ``"FST"`` (floating slab).
    length : float
        Section length, m; a whole number of fastener spacings (and, on FST, of
        slab lengths).
    fastener_stiffness : float or None
        kf on this section, N/m; None = ``Scenario.fastener.stiffness``.
    fastener_damping : float or None
        cf on this section, N·s/m; None = ``Scenario.fastener.damping``.
    """

    kind: str
    length: float
    fastener_stiffness: float | None = None
    fastener_damping: float | None = None


@dataclass(frozen=True)
class Slab:
    """Floating slab (whole slab, both rails) on steel-spring isolators.

    Parameters
    ----------
    length : float
        Ls, slab length, m. [est]
    width : float
        Slab width, m. [est]
    thickness : float
        Slab thickness, m. [est]
    youngs_modulus : float
        Concrete E, Pa.
    density : float
        Concrete density, kg/m³.
    support_stiffness : float
        ks, isolator stiffness per rail line, N/m. [est]
    support_damping : float
        cs, isolator damping per rail line, N·s/m. [est]
    support_spacing : float
        as, isolator spacing, m. [est]
    n_elastic_modes : int
        NS, number of free–free elastic modes (plus two rigid modes).
    damping_ratio : float
        Modal damping ratio of the elastic slab modes, –.
    """

    length: float = 25.0
    width: float = 3.0
    thickness: float = 0.40
    youngs_modulus: float = 3.6e10
    density: float = 2_500.0
    support_stiffness: float = 6.9e6
    support_damping: float = 7.5e4
    support_spacing: float = 1.25
    n_elastic_modes: int = 16
    damping_ratio: float = 0.0

    @property
    def mass(self) -> float:
        """Ms per rail (half the slab), kg."""
        return self.density * self.length * self.width * self.thickness / 2

    @property
    def bending_stiffness(self) -> float:
        """EsIs per rail (half the slab), N·m²."""
        return self.youngs_modulus * self.width * self.thickness**3 / 12 / 2


@dataclass(frozen=True)
class Contact:
    """Nonlinear Hertz wheel–rail contact.

    Parameters
    ----------
    tread : str
        ``"worn"`` (G = 3.86 R^-0.115 × 1e-8) or ``"conical"``
        (G = 4.57 R^-0.149 × 1e-8).
    """

    tread: str = "worn"


@dataclass(frozen=True)
class RandomIrregularity:
    """Random vertical rail irregularity from a one-sided PSD (spec §1.4).

    Parameters
    ----------
    spectrum : str
        One of ``american5``, ``american6``, ``german_low``, ``german_high``.
    min_wavelength : float
        Shortest wavelength in the band, m. [est]
    max_wavelength : float
        Longest wavelength in the band, m. [est]
    n_frequencies : int
        Number of spatial frequencies in the spectral representation, –.
    seed : int
        Seed of the phase draw (numpy SeedSequence entropy), –.
    """

    spectrum: str = "american6"
    min_wavelength: float = 1.0
    max_wavelength: float = 50.0
    n_frequencies: int = 2_000
    seed: int = 0

    def validate(self) -> RandomIrregularity:
        """Check spectrum name, band and frequency count; raise :class:`ScenarioError`."""
        if self.spectrum not in SPECTRA:
            raise ScenarioError("irregularity.spectrum", self.spectrum, f"one of {SPECTRA}")
        if not 0 < self.min_wavelength < self.max_wavelength:
            raise ScenarioError(
                "irregularity.min_wavelength",
                self.min_wavelength,
                f"0 < min_wavelength < max_wavelength ({self.max_wavelength} m)",
            )
        if self.n_frequencies < 1:
            raise ScenarioError("irregularity.n_frequencies", self.n_frequencies, ">= 1")
        return self


@dataclass(frozen=True)
class ProfileIrregularity:
    """A measured or hand-made irregularity profile, linearly interpolated.

    Parameters
    ----------
    x : tuple of float
        Positions in track coordinates (0 at the start of the first listed
        section), m, strictly increasing. Zero outside the range.
    z : tuple of float
        Irregularity at ``x``, m, positive = dip.
    """

    x: tuple[float, ...] = ()
    z: tuple[float, ...] = ()

    @classmethod
    def from_csv(cls, path: str | Path) -> ProfileIrregularity:
        """Read a two-column CSV with header ``x_m,z_m`` (or any two columns in m)."""
        import numpy as np

        data = np.genfromtxt(path, delimiter=",", names=True)
        names = data.dtype.names
        return cls(tuple(map(float, data[names[0]])), tuple(map(float, data[names[1]])))


@dataclass(frozen=True)
class Solver:
    """Zhai explicit integration and the run's extent.

    Parameters
    ----------
    time_step : float
        Δt, s.
    psi : float
        ψ of Zhai's method, –.
    phi : float
        φ of Zhai's method, –.
    entry_clearance : float
        Distance of the trailing wheel from the entry end of the rail at the
        start, m.
    exit_clearance : float
        Distance of the leading wheel from the exit end of the rail at the end, m.
    """

    time_step: float = 1e-4
    psi: float = 0.5
    phi: float = 0.5
    entry_clearance: float = 20.0
    exit_clearance: float = 20.0


@dataclass(frozen=True)
class Output:
    """What the global run records.

    Parameters
    ----------
    fasteners_per_side : int
        Number of labelled fasteners recorded on each side of the line (FL1…,
        FR1…), –.
    decimation : int
        Store every n-th time step of the histories, –. Peaks and amplitudes
        in the summary are taken over every step regardless.
    """

    fasteners_per_side: int = 10
    decimation: int = 1


@dataclass(frozen=True)
class Clip:
    """Type-e elastic bar: installation and FE-model settings.

    Parameters
    ----------
    clamping_force : float
        F_clamp, toe load of one clip at installation, N. [est] e2000 class.
    toe_stiffness : float
        k_toe, toe stiffness of one clip used by the preloaded rail seat, N/m.
        [est]; the FE model computes its own and the pipeline compares.
    geometry : ClipGeometry
        Centreline and bar dimensions, m.
    """

    clamping_force: float = 10e3
    toe_stiffness: float = 1.0e6
    geometry: ClipGeometry = field(default_factory=ClipGeometry)


@dataclass(frozen=True)
class Material:
    """Clip steel 60Si2Mn (GB/T 1222 minima).

    Parameters
    ----------
    youngs_modulus : float
        E, Pa.
    poisson_ratio : float
        ν, –.
    ultimate_strength : float
        S_b, tensile strength used by Goodman, Pa.
    yield_strength : float
        Yield strength, Pa.
    """

    youngs_modulus: float = 206e9
    poisson_ratio: float = 0.29
    ultimate_strength: float = 1274e6
    yield_strength: float = 1176e6


@dataclass(frozen=True)
class Fatigue:
    """P–S–N curve log10 N = a − b log10 S (S in MPa) and design target.

    Parameters
    ----------
    psn_a : float
        a, –. [est] through the paper's point (681.22 MPa, 1 093 956.4).
    psn_b : float
        b, –. [est]
    survival : float
        Survival probability of the curve, –.
    design_cycles : float
        Design cycle count of a clip, –.
    """

    psn_a: float = 40.03845
    psn_b: float = 12.0
    survival: float = 0.95
    design_cycles: float = 5e6


@dataclass(frozen=True)
class Traffic:
    """Traffic on the analysed track (the paper's).

    Parameters
    ----------
    cars_per_train : int
        Cars per train, –.
    trains_per_hour : float
        Trains per hour on the analysed track, 1/h.
    hours_per_day : float
        Operating hours per day, h.
    days_per_year : float
        Operating days per year, d.
    """

    cars_per_train: int = 6
    trains_per_hour: float = 20.0
    hours_per_day: float = 17.0
    days_per_year: float = 365.0


@dataclass(frozen=True)
class Transition:
    """Design measures at the transition line (all off by default: the paper's case).

    Parameters
    ----------
    zone_fasteners : int
        n, fasteners on each side of the line in a graded zone (0 = none), –.
        Fastener r = 1…n from the line (FLr, FRr) takes a stiffness graded from
        its section's kf (at r = n + 1) towards ``zone_line_stiffness`` (at the
        line): k = ks + w (kL − ks) (linear) or ks (kL/ks)^w (geometric),
        w = (n + 1 − r)/(n + 1). Physical meaning: fasteners of intermediate
        stiffness laid either side of the line. Sensible range 0–15.
    zone_line_stiffness : float or None
        kL, the stiffness the zone grades towards at the line, N/m; None = the
        geometric mean of the two sections' kf (so equal sections give no zone).
        Sensible range 5e6–80e6 N/m (soft resilient baseplates to stiff pads).
    zone_grading : str
        ``"linear"`` or ``"geometric"``.
    end_isolators : int
        m, isolators (per rail line) nearest the line, at the end of the slab
        adjacent to it, made stiffer by ``end_isolator_factor``, –. Sensible 0–8.
    end_isolator_factor : float
        Stiffness factor of those isolators, –. Sensible 1–5 (denser or stiffer
        springs under the slab end).
    end_slab_length : float or None
        Le, length of the slab adjacent to the line, m; None = ``slab.length``.
        The regular slab at the line is cut in two, Ls − Le and Le (the short
        one at the line), so the section keeps its length and gains one joint.
        A whole number of isolator spacings; sensible 5–25 m.
    """

    zone_fasteners: int = 0
    zone_line_stiffness: float | None = None
    zone_grading: str = "linear"
    end_isolators: int = 0
    end_isolator_factor: float = 1.0
    end_slab_length: float | None = None


G = 9.81  # gravitational acceleration, m/s²


def _default_track() -> tuple[Section, ...]:
    return (Section("FST", 75.0), Section("MRT", 75.0))


@dataclass(frozen=True)
class Scenario:
    """Every input of one global–local evaluation (SI units but ``speed_kmh``).

    Parameters
    ----------
    speed_kmh : float
        Vehicle speed v, km/h.
    direction : str
        ``"FST->MRT"`` runs through ``track`` in list order, ``"MRT->FST"`` in
        reverse.
    track : tuple of Section
        Sections in track order; the interface between the first two is the
        transition line.
    irregularity : RandomIrregularity, ProfileIrregularity or None
        Rail irregularity; None = smooth rail.
    """

    speed_kmh: float = 120.0
    direction: str = "FST->MRT"
    vehicle: Vehicle = field(default_factory=Vehicle)
    rail: Rail = field(default_factory=Rail)
    fastener: Fastener = field(default_factory=Fastener)
    track: tuple[Section, ...] = field(default_factory=_default_track)
    slab: Slab = field(default_factory=Slab)
    transition: Transition = field(default_factory=Transition)
    contact: Contact = field(default_factory=Contact)
    irregularity: RandomIrregularity | ProfileIrregularity | None = field(
        default_factory=RandomIrregularity
    )
    solver: Solver = field(default_factory=Solver)
    output: Output = field(default_factory=Output)
    clip: Clip = field(default_factory=Clip)
    material: Material = field(default_factory=Material)
    fatigue: Fatigue = field(default_factory=Fatigue)
    traffic: Traffic = field(default_factory=Traffic)

    # ----------------------------------------------------------------- derived
    @property
    def speed(self) -> float:
        """v, m/s."""
        return self.speed_kmh / 3.6

    @property
    def track_length(self) -> float:
        """L, total length of the track (and of the rail), m."""
        return sum(s.length for s in self.track)

    @property
    def transition_x(self) -> float:
        """Position of the transition line (end of the first section), m."""
        return self.track[0].length

    # ------------------------------------------------------------ variations
    def replace(self, **changes) -> Scenario:
        """Return a copy with fields changed by dotted path.

        ``scenario.replace(**{"slab.support_stiffness": 8e6, "speed_kmh": 100})``.
        Whole sub-objects can be replaced too (``irregularity=None``). Unknown
        paths raise :class:`ScenarioError`.
        """
        return _replace(self, changes, prefix="")

    # --------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        """Plain nested dict (JSON/TOML-ready) of every field."""
        return _to_plain(self)

    @classmethod
    def from_dict(cls, data: dict) -> Scenario:
        """Build from a (possibly partial) nested dict; missing fields keep defaults."""
        return _replace(cls(), _flatten(data), prefix="")

    def to_toml(self, path: str | Path | None = None) -> str:
        """TOML text of the whole scenario; written to ``path`` if given."""
        text = tomli_w.dumps(_toml_ready(self.to_dict()))
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read a (possibly partial) scenario from a TOML file."""
        with open(path, "rb") as f:
            data = tomllib.load(f)
        return cls.from_dict(_from_toml_ready(data))

    def canonical(self) -> Scenario:
        """The same physical scenario with no-op design measures reset to their defaults
        (a graded zone between equal stiffnesses, isolator factor 1, end slab of the
        regular length), so equal physics gives equal keys."""
        t = self.transition
        if len(self.track) < 2:  # invalid anyway (validate says so); nothing to normalise
            return self
        k0 = self.track[0].fastener_stiffness or self.fastener.stiffness
        k1 = self.track[1].fastener_stiffness or self.fastener.stiffness
        k_line = t.zone_line_stiffness if t.zone_line_stiffness is not None else math.sqrt(k0 * k1)
        changes = {}
        if t.zone_fasteners == 0 or (k0 == k1 == k_line):
            changes.update(zone_fasteners=0, zone_line_stiffness=None, zone_grading="linear")
        if t.end_isolators == 0 or t.end_isolator_factor == 1.0:
            changes.update(end_isolators=0, end_isolator_factor=1.0)
        if t.end_slab_length == self.slab.length:
            changes.update(end_slab_length=None)
        return dataclasses.replace(self, transition=dataclasses.replace(t, **changes))

    def key(self) -> str:
        """Stable content hash (16 hex digits) of every field of :meth:`canonical`."""
        text = json.dumps(self.canonical().to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    # ------------------------------------------------------------ validation
    def validate(self) -> Scenario:
        """Check every field; raise :class:`ScenarioError` naming the first bad one."""
        _check_finite(self, "")
        if not 0 < self.speed_kmh <= 500:
            raise ScenarioError("speed_kmh", self.speed_kmh, "0 < speed_kmh <= 500 km/h")
        if self.direction not in DIRECTIONS:
            raise ScenarioError("direction", self.direction, f"one of {DIRECTIONS}")
        for obj, prefix in (
            (self.vehicle, "vehicle"),
            (self.rail, "rail"),
            (self.slab, "slab"),
            (self.material, "material"),
        ):
            for f in fields(obj):
                v = getattr(obj, f.name)
                if f.name in ("n_modes", "damping_ratio"):
                    continue
                if isinstance(v, (int, float)) and v <= 0:
                    raise ScenarioError(f"{prefix}.{f.name}", v, "a positive number")
        for name in ("rail.damping_ratio", "slab.damping_ratio"):
            v = _get(self, name)
            if not 0 <= v < 1:
                raise ScenarioError(name, v, "0 <= damping ratio < 1")
        if self.rail.n_modes < 0:
            raise ScenarioError("rail.n_modes", self.rail.n_modes, "0 (automatic) or >= 1")
        if self.slab.n_elastic_modes < 0:
            raise ScenarioError("slab.n_elastic_modes", self.slab.n_elastic_modes, ">= 0")
        self._validate_fastener_and_track()
        self._validate_transition()
        self._validate_solver_output()
        self._validate_irregularity()
        self._validate_clip_fatigue()
        return self

    def _validate_fastener_and_track(self) -> None:
        f = self.fastener
        for name in ("stiffness", "spacing"):
            if getattr(f, name) <= 0:
                raise ScenarioError(f"fastener.{name}", getattr(f, name), "a positive number")
        if f.damping < 0:
            raise ScenarioError("fastener.damping", f.damping, ">= 0 N·s/m")
        if f.seat not in ("linear", "preloaded"):
            raise ScenarioError("fastener.seat", f.seat, "'linear' or 'preloaded'")
        if len(self.track) < 2:
            raise ScenarioError("track", len(self.track), "at least two sections")
        for i, s in enumerate(self.track):
            p = f"track[{i}]"
            if s.kind not in ("MRT", "FST"):
                raise ScenarioError(f"{p}.kind", s.kind, "'MRT' or 'FST'")
            n = s.length / f.spacing
            if s.length <= 0 or abs(n - round(n)) > 1e-9 * max(1.0, n):
                raise ScenarioError(
                    f"{p}.length",
                    s.length,
                    f"a positive whole number of fastener spacings ({f.spacing} m)",
                )
            if s.kind == "FST":
                m = s.length / self.slab.length
                if abs(m - round(m)) > 1e-9 * max(1.0, m):
                    raise ScenarioError(
                        f"{p}.length",
                        s.length,
                        f"a whole number of slab lengths ({self.slab.length} m) on FST",
                    )
                k = self.slab.length / self.slab.support_spacing
                if abs(k - round(k)) > 1e-9 * max(1.0, k):
                    raise ScenarioError(
                        "slab.support_spacing",
                        self.slab.support_spacing,
                        f"a whole fraction of the slab length ({self.slab.length} m)",
                    )
            if s.fastener_stiffness is not None and s.fastener_stiffness <= 0:
                raise ScenarioError(f"{p}.fastener_stiffness", s.fastener_stiffness, "> 0 N/m")
            if s.fastener_damping is not None and s.fastener_damping < 0:
                raise ScenarioError(f"{p}.fastener_damping", s.fastener_damping, ">= 0 N·s/m")

    def end_slab_length(self, section: int) -> float:
        """Length of the shortened slab in ``track[section]`` (0 if it has none), m.

        Only the FST sections either side of the line carry one, next to the line.
        """
        t = self.transition
        if t.end_slab_length is None or section not in (0, 1):
            return 0.0
        return t.end_slab_length if self.track[section].kind == "FST" else 0.0

    def _validate_transition(self) -> None:
        t = self.transition
        a = self.fastener.spacing
        n_side = min(round(self.track[0].length / a), round(self.track[1].length / a))
        if not 0 <= t.zone_fasteners <= n_side:
            raise ScenarioError(
                "transition.zone_fasteners", t.zone_fasteners, f"0 … {n_side} (per side)"
            )
        if t.zone_line_stiffness is not None and t.zone_line_stiffness <= 0:
            raise ScenarioError("transition.zone_line_stiffness", t.zone_line_stiffness, "> 0 N/m")
        if t.zone_grading not in ("linear", "geometric"):
            raise ScenarioError(
                "transition.zone_grading", t.zone_grading, "'linear' or 'geometric'"
            )
        fst_at_line = "FST" in (self.track[0].kind, self.track[1].kind)
        n_iso = round(self.slab.length / self.slab.support_spacing)
        if t.end_isolator_factor <= 0:
            raise ScenarioError("transition.end_isolator_factor", t.end_isolator_factor, "> 0")
        if t.end_isolators < 0 or (t.end_isolators and not fst_at_line):
            raise ScenarioError(
                "transition.end_isolators",
                t.end_isolators,
                ">= 0, and 0 unless a floating slab meets the line",
            )
        if t.end_slab_length is not None:
            e = t.end_slab_length
            k = e / self.slab.support_spacing if e > 0 else 0.5
            if not fst_at_line or abs(k - round(k)) > 1e-9 * max(1.0, k) or e > self.slab.length:
                raise ScenarioError(
                    "transition.end_slab_length",
                    e,
                    "None, or 0 < length <= slab.length, a whole number of isolator spacings "
                    f"({self.slab.support_spacing} m), with a floating slab at the line",
                )
            n_iso = min(n_iso, round(e / self.slab.support_spacing))
        if t.end_isolators > n_iso:
            raise ScenarioError(
                "transition.end_isolators", t.end_isolators, f"<= {n_iso} isolators of the end slab"
            )

    def _validate_solver_output(self) -> None:
        s = self.solver
        if s.time_step <= 0:
            raise ScenarioError("solver.time_step", s.time_step, "a positive time step in s")
        for name in ("psi", "phi"):
            v = getattr(s, name)
            if not 0 <= v <= 1:
                raise ScenarioError(f"solver.{name}", v, "0 <= value <= 1")
        for name in ("entry_clearance", "exit_clearance"):
            v = getattr(s, name)
            if v < 20.0:
                raise ScenarioError(
                    f"solver.{name}",
                    v,
                    ">= 20 m: every wheel must stay at least 20 m from the rail ends",
                )
        o = self.output
        if o.fasteners_per_side < 1:
            raise ScenarioError("output.fasteners_per_side", o.fasteners_per_side, ">= 1")
        if o.decimation < 1:
            raise ScenarioError("output.decimation", o.decimation, ">= 1")

    def _validate_irregularity(self) -> None:
        irr = self.irregularity
        if isinstance(irr, RandomIrregularity):
            irr.validate()
            if irr.max_wavelength > self.track_length:
                raise ScenarioError(
                    "irregularity.max_wavelength",
                    irr.max_wavelength,
                    f"at most the track length ({self.track_length} m)",
                )
        elif isinstance(irr, ProfileIrregularity):
            if len(irr.x) != len(irr.z) or len(irr.x) < 2:
                raise ScenarioError("irregularity.x", len(irr.x), "x and z of equal length >= 2")
            if any(b <= a for a, b in zip(irr.x, irr.x[1:], strict=False)):
                raise ScenarioError("irregularity.x", "not increasing", "strictly increasing x")
        elif irr is not None:
            raise ScenarioError(
                "irregularity", irr, "RandomIrregularity, ProfileIrregularity or None"
            )

    def _validate_clip_fatigue(self) -> None:
        c = self.clip
        c.geometry.validate("clip.geometry")
        if c.clamping_force <= 0:
            raise ScenarioError("clip.clamping_force", c.clamping_force, "> 0 N")
        if c.toe_stiffness <= 0:
            raise ScenarioError("clip.toe_stiffness", c.toe_stiffness, "> 0 N/m")
        if self.fatigue.psn_b <= 0:
            raise ScenarioError("fatigue.psn_b", self.fatigue.psn_b, "> 0")
        if not 0 < self.fatigue.survival < 1:
            raise ScenarioError("fatigue.survival", self.fatigue.survival, "0 < survival < 1")
        t = self.traffic
        for name in ("cars_per_train", "trains_per_hour", "hours_per_day", "days_per_year"):
            if getattr(t, name) <= 0:
                raise ScenarioError(f"traffic.{name}", getattr(t, name), "> 0")
        if t.hours_per_day > 24:
            raise ScenarioError("traffic.hours_per_day", t.hours_per_day, "<= 24 h")


# ---------------------------------------------------------------- helpers
_IRREGULARITY_KINDS = {"random": RandomIrregularity, "profile": ProfileIrregularity}


def _get(obj, path: str):
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _to_plain(obj):
    if is_dataclass(obj):
        out = {f.name: _to_plain(getattr(obj, f.name)) for f in fields(obj)}
        if isinstance(obj, (RandomIrregularity, ProfileIrregularity)):
            out = {"kind": _kind_of(obj), **out}
        return out
    if isinstance(obj, tuple):
        return [_to_plain(v) for v in obj]
    return obj


def _kind_of(irr) -> str:
    return next(k for k, c in _IRREGULARITY_KINDS.items() if isinstance(irr, c))


def _flatten(data: dict, prefix: str = "") -> dict:
    """Nested dict -> {dotted path: leaf}; lists (track, profile x/z) are leaves."""
    out = {}
    for k, v in data.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict) and path not in ("irregularity",):
            out.update(_flatten(v, path + "."))
        else:
            out[path] = v
    return out


def _toml_ready(d: dict) -> dict:
    d = dict(d)
    if d.get("irregularity") is None:
        d["irregularity"] = {"kind": "none"}
    for k, v in list(d.items()):
        if isinstance(v, dict):
            d[k] = {kk: vv for kk, vv in v.items() if vv is not None}
        elif isinstance(v, list):
            d[k] = [{kk: vv for kk, vv in x.items() if vv is not None} for x in v]
    return d


def _from_toml_ready(d: dict) -> dict:
    irr = d.get("irregularity")
    if isinstance(irr, dict) and irr.get("kind") == "none":
        d = {**d, "irregularity": None}
    return d


def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _coerce(path: str, hint, value):
    """Convert a TOML/CLI value to the field's declared type, or raise."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        if value is None and type(None) in args:
            return None
        if path == "irregularity":
            return _coerce_irregularity(value)
        inner = [a for a in args if a is not type(None)]
        return _coerce(path, inner[0], value)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(path, value, "a number")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(path, value, "an integer")
        if isinstance(value, float) and not value.is_integer():
            raise ScenarioError(path, value, "an integer")
        return int(value)
    if hint is str:
        if not isinstance(value, str):
            raise ScenarioError(path, value, "a string")
        return value
    if origin is tuple and path == "track":
        return tuple(_coerce_section(f"track[{i}]", s) for i, s in enumerate(value))
    if origin is tuple:
        try:
            return tuple(float(v) for v in value)
        except (TypeError, ValueError):
            raise ScenarioError(path, value, "a sequence of numbers") from None
    if is_dataclass(hint):
        if isinstance(value, hint):
            return value
        if isinstance(value, dict):
            return _replace(hint(), _flatten(value), prefix=path + ".")
        raise ScenarioError(path, value, f"a {hint.__name__} or a table of its fields")
    return value


def _coerce_section(path: str, value) -> Section:
    if isinstance(value, Section):
        return value
    if not isinstance(value, dict) or "kind" not in value or "length" not in value:
        raise ScenarioError(path, value, "a Section or a table with kind and length")
    names = {f.name for f in fields(Section)}
    for k in value:
        if k not in names:
            raise ScenarioError(f"{path}.{k}", value[k], f"a field of Section: {sorted(names)}")
    hints = _hints(Section)
    return Section(**{k: _coerce(f"{path}.{k}", hints[k], v) for k, v in value.items()})


def _coerce_irregularity(value):
    if value is None or isinstance(value, (RandomIrregularity, ProfileIrregularity)):
        return value
    if not isinstance(value, dict):
        raise ScenarioError("irregularity", value, "None, a table or an irregularity object")
    value = dict(value)
    kind = value.pop("kind", "random")
    if kind == "none":
        return None
    if kind not in _IRREGULARITY_KINDS:
        raise ScenarioError("irregularity.kind", kind, "'random', 'profile' or 'none'")
    cls = _IRREGULARITY_KINDS[kind]
    return _replace(cls(), value, prefix="irregularity.")


def _replace(obj, changes: dict, prefix: str):
    """Apply {dotted path: value} to a frozen dataclass tree."""
    hints = _hints(type(obj))
    names = {f.name for f in fields(obj)}
    direct, nested = {}, {}
    for path, value in changes.items():
        head, _, rest = path.partition(".")
        if head not in names:
            raise ScenarioError(
                prefix + path, value, f"a field of {type(obj).__name__}: {sorted(names)}"
            )
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            direct[head] = _coerce(prefix + head, hints[head], value)
    for head, sub in nested.items():
        current = direct.get(head, getattr(obj, head))
        if isinstance(current, tuple) and current and is_dataclass(current[0]):
            direct[head] = _replace_items(current, sub, prefix + head)
            continue
        if current is None or not is_dataclass(current):
            raise ScenarioError(
                prefix + head + "." + next(iter(sub)),
                next(iter(sub.values())),
                f"{prefix + head} is {current!r}; set it to a table first",
            )
        direct[head] = _replace(current, sub, prefix=prefix + head + ".")
    return dataclasses.replace(obj, **direct)


def _replace_items(items: tuple, changes: dict, prefix: str) -> tuple:
    """``{"1.fastener_stiffness": v}`` on a tuple of dataclasses (e.g. ``track``)."""
    items = list(items)
    by_index: dict[int, dict] = {}
    for path, value in changes.items():
        idx, _, rest = path.partition(".")
        if not idx.isdigit() or int(idx) >= len(items) or not rest:
            raise ScenarioError(
                f"{prefix}.{path}", value, f"{prefix}.<index 0…{len(items) - 1}>.<field>"
            )
        by_index.setdefault(int(idx), {})[rest] = value
    for i, sub in by_index.items():
        items[i] = _replace(items[i], sub, prefix=f"{prefix}[{i}].")
    return tuple(items)


def _check_finite(obj, prefix: str) -> None:
    for f in fields(obj):
        v = getattr(obj, f.name)
        path = prefix + f.name
        if is_dataclass(v):
            _check_finite(v, path + ".")
        elif isinstance(v, float) and not math.isfinite(v):
            raise ScenarioError(path, v, "a finite number")
        elif isinstance(v, tuple):
            for i, item in enumerate(v):
                if is_dataclass(item):
                    _check_finite(item, f"{path}[{i}].")
                elif isinstance(item, float) and not math.isfinite(item):
                    raise ScenarioError(f"{path}[{i}]", item, "a finite number")
