"""Parametric geometry of the type-e elastic bar (rail clip).

Placeholder: the FE work (issue 3) fills in the centreline dimensions.
All lengths in metres.
"""

from dataclasses import dataclass

__all__ = ["ClipGeometry"]


@dataclass(frozen=True)
class ClipGeometry:
    """Dimensions of the e-clip centreline and bar.

    Parameters
    ----------
    bar_diameter : float
        Diameter of the round bar, m. [est] e2000 class: 0.020 m.
    """

    bar_diameter: float = 0.020
