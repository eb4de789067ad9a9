"""Stroke ordering within a layer: random, RGB and HSV rules (Kagaya §5.3), and by salience."""

from .rules import (
    EVALUATION_ORDERS,
    HUE_MODES,
    METHODS,
    SV_MODES,
    Ordering,
    OrderingError,
    all_orderings,
    order_strokes,
    order_within_layers,
    ordering_salience,
    parse_ordering,
    salience_order,
    stroke_salience,
)

__all__ = ['Ordering', 'OrderingError', 'parse_ordering', 'all_orderings', 'order_strokes', 'order_within_layers', 'ordering_salience', 'salience_order', 'stroke_salience', 'METHODS', 'EVALUATION_ORDERS', 'HUE_MODES', 'SV_MODES']
