"""What the web side and the workers both read: an owner's stored model as a
:class:`painter.salience.SalienceModel`, and a photo's salience analysis,
cached per process (``app.extensions["painterly.salience_cache"]``)."""

from __future__ import annotations

from flask import current_app

from ..db import get_db
from ..models import SalienceModelRow

__all__ = ["BUILTIN_PREFIX", "engine_model", "model_key", "analysis_cache", "cached_analysis"]

_KEY = "painterly.salience_cache"
#: Model keys of the built-in models (``builtin:default``); a stored one's key is its id.
BUILTIN_PREFIX = "builtin:"


def model_key(model_id, model_name):
    """The cache key of a model: the stored row's id, or ``builtin:<name>``."""
    return model_id if model_id else BUILTIN_PREFIX + model_name


def engine_model(model_id, model_name):
    """The engine's model: a stored row's :class:`~painter.salience.SalienceModel` (its
    ``name`` is the row's id, so analyses of two models never mix), or a built-in name.

    Raises
    ------
    painter.salience.SalienceError
        If the stored model is gone (deleted while a painting used it).
    """
    from painter.salience import SalienceError, SalienceModel

    if not model_id:
        return model_name
    row = get_db().get(SalienceModelRow, model_id)
    if row is None:
        raise SalienceError(f"the salience model {model_name!r} was deleted", field="model")
    model = SalienceModel.from_bytes(row.data)
    return SalienceModel(name=row.id, classes=model.classes, centres=model.centres,
                         labels=model.labels, bandwidth=model.bandwidth,
                         harmonics=model.harmonics, eps=model.eps)


def analysis_cache(app=None):
    """The per-process LRU of analyses (created on first use)."""
    from ..evolutions.cache import PreviewCache

    app = app or current_app
    cache = app.extensions.get(_KEY)
    if cache is None:
        cache = app.extensions.setdefault(_KEY, PreviewCache(app.config["SALIENCE_CACHE_SIZE"]))
    return cache


def cached_analysis(image_id, max_size, params, model_id, model_name, pixels):
    """The :func:`painter.painters.salience.analyse` of a photo, once per process.

    ``pixels()`` returns the photo at the painting's size; the analysis is
    deterministic in it, the parameters it reads and the model, so every
    worker rebuilds the same one.
    """
    from painter.painters.salience import analyse

    key = ("analysis", image_id, int(max_size), model_key(model_id, model_name),
           float(params.gradient_sigma), float(params.jnd), float(params.jnd_spread))
    return analysis_cache().get(
        key, lambda: analyse(pixels(), params, model=engine_model(model_id, model_name)))
