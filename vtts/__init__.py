"""vtts: vehicle–track transition dynamics and rail-clip fatigue (global–local method)."""

from vtts.errors import ScenarioError, SimulationError
from vtts.scenario import (
    Clip,
    Contact,
    Fastener,
    Fatigue,
    Material,
    Output,
    ProfileIrregularity,
    Rail,
    RandomIrregularity,
    Scenario,
    Section,
    Slab,
    Solver,
    Traffic,
    Vehicle,
)

__all__ = [
    "Clip",
    "Contact",
    "Fastener",
    "Fatigue",
    "Material",
    "Output",
    "ProfileIrregularity",
    "Rail",
    "RandomIrregularity",
    "Scenario",
    "ScenarioError",
    "Section",
    "SimulationError",
    "Slab",
    "Solver",
    "Traffic",
    "Vehicle",
]

from vtts import fatigue, irregularity  # noqa: E402
from vtts.global_model import run_global  # noqa: E402
from vtts.irregularity import cosine_dip, settlement_step  # noqa: E402
from vtts.result import GlobalResult  # noqa: E402

__all__ += [
    "GlobalResult",
    "cosine_dip",
    "fatigue",
    "irregularity",
    "run_global",
    "settlement_step",
]
