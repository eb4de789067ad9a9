"""Hertzmann's multi-layer curved-stroke painter with Kagaya's style maps."""

from .painter import paint

__all__ = ['paint']
