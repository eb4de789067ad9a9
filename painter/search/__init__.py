"""Search over painting parameters: spaces, GA operators, interactive sessions."""

from .evolution import (
    CONVERGENCE_THRESHOLD,
    CONVERGENCE_WINDOW,
    SIGMA,
    Candidate,
    GenerationStats,
    InteractiveGA,
    ParameterSpace,
    Rating,
    StaleCandidate,
    fitness,
    has_converged,
    next_generation,
    select_display,
)

__all__ = ['ParameterSpace', 'fitness', 'select_display', 'next_generation', 'InteractiveGA', 'Candidate', 'Rating', 'GenerationStats', 'StaleCandidate', 'has_converged', 'SIGMA', 'CONVERGENCE_WINDOW', 'CONVERGENCE_THRESHOLD']
