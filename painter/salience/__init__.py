"""The trainable image salience measure of Collomosse and Hall (seed 000 §2.2.1).

Every pixel is described by its circular signal: RGB sampled on rings of
radius 1..3 px (steps of 0.5) at every π/16 (:mod:`._sampling`).  Three
operators give three probabilities, whose product is the salience (eq. 5):

* ``rarity`` (eqs 6-8): the Mahalanobis distance of the signal under the
  image's own eigenmodel, turned into the share of the total distance held by
  the pixels no rarer than it (:mod:`._rarity`);
* ``visibility`` (eqs 9-11): how far the colour change on each ring exceeds
  one just noticeable difference ``τ`` with spread ``σ`` (:mod:`._visibility`);
* ``classification`` (eqs 12-13): rotation-invariant Fourier magnitudes of
  each ring (:mod:`._features`) against a trained :class:`SalienceModel` of
  named classes and "not salient" (:mod:`._model`).

:func:`measure_salience` returns a :class:`SalienceResult` (salience map,
class probabilities, class per pixel).  :func:`train_model` trains a model
from photos and label masks; :func:`load_model` finds a built-in model
(``"default"``, trained by :mod:`painter.salience.train_default`) or reads a
file.
"""

from ._measure import (
    CLASS_COLOURS,
    JND,
    JND_SPREAD,
    SalienceResult,
    class_image,
    measure_salience,
)
from ._model import (
    BUILTIN_MODELS,
    NOT_SALIENT,
    UNLABELLED,
    SalienceError,
    SalienceModel,
    load_model,
    train_model,
)
from ._rarity import rarity
from ._visibility import colour_gradient, visibility

__all__ = ["measure_salience", "SalienceResult", "class_image", "SalienceModel",
           "SalienceError", "train_model", "load_model", "BUILTIN_MODELS", "NOT_SALIENT",
           "UNLABELLED", "JND", "JND_SPREAD", "CLASS_COLOURS", "rarity", "visibility",
           "colour_gradient"]
