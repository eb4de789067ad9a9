"""Search over painting parameters: spaces, GA operators, interactive sessions."""

from .evolution import (
    SEGMENTATION_PARAMETERS,
    SIGMA,
    Candidate,
    GenerationStats,
    InteractiveGA,
    ParameterSpace,
    Rating,
    StaleCandidate,
    fitness,
    next_generation,
    select_display,
)

__all__ = ['ParameterSpace', 'fitness', 'select_display', 'next_generation', 'InteractiveGA', 'Candidate', 'Rating', 'GenerationStats', 'StaleCandidate', 'SEGMENTATION_PARAMETERS', 'SIGMA']
