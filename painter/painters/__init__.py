"""The painting algorithms, one subpackage each, and what they return."""

from .result import CANVAS_COLOR, Painting, Progress

__all__ = ['CANVAS_COLOR', 'Painting', 'Progress']
