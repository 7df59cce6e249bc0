"""Warnings and errors the surrogates raise when a result should not be trusted."""

__all__ = [
    "ExtrapolationWarning",
    "SmallDesignWarning",
    "SurrogateQualityError",
    "SurrogateQualityWarning",
]


class SurrogateQualityWarning(UserWarning):
    """The surrogate's leave-one-out Q² is below its threshold."""


class SurrogateQualityError(ValueError):
    """A surrogate below its Q² threshold was about to feed a Sobol analysis."""


class ExtrapolationWarning(UserWarning):
    """A query lies inside the declared bounds but outside the training data."""


class SmallDesignWarning(UserWarning):
    """Fewer training samples than the 10·d rule of thumb (Loeppky et al. 2009)."""
