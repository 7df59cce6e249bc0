"""Exceptions raised by the workbench."""

__all__ = ["ScenarioError", "SimulationError"]


class ScenarioError(ValueError):
    """A scenario field has a value the model cannot accept.

    The message always names the field (dotted path), the value given and what
    is allowed, and is raised before any expensive work starts.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is not allowed: {allowed}")


class SimulationError(RuntimeError):
    """The time integration diverged; the message names the time and the DOF."""
