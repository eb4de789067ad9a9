"""The salience map: P_salient = P_rare · P_visible · P_class (seed 000 eq. 5)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..imageio import check_image
from ..rng import check_random_state
from ._model import SalienceError, load_model
from ._rarity import rarity
from ._sampling import WINDOW
from ._visibility import visibility

__all__ = ["SalienceResult", "measure_salience", "class_image", "JND", "JND_SPREAD",
           "CLASS_COLOURS"]

#: Default just noticeable difference τ (RGB units per pixel) and its spread σ.
JND, JND_SPREAD = 0.02, 0.01
#: Colours of the class image (edge red, ridge green, corner blue, as in the source's
#: Fig. 3, then further classes); "not salient" is black.
CLASS_COLOURS = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1],
                          [0, 1, 1], [1, 0.5, 0], [0.5, 0, 1]], np.float32)


@dataclass(eq=False)
class SalienceResult:
    """The salience of one image.

    Attributes
    ----------
    salience : (H, W) float32 ndarray
        ``P_salient`` in [0, 1].
    probabilities : (H, W, K) float32 ndarray
        Probability of each salient class of the model (the rest, to 1, is
        "not salient").
    classes : (H, W) int16 ndarray
        The most probable class per pixel: ``k`` for ``class_names[k]``, -1
        where "not salient" is more probable than every class.
    class_names : tuple of str
    rarity, visibility, p_class : (H, W) float32 ndarray
        The three operators (``p_class`` is the largest class probability).
    model : str
        Name of the model used.
    timings : dict of str to float
    """

    salience: np.ndarray
    probabilities: np.ndarray
    classes: np.ndarray
    class_names: tuple
    rarity: np.ndarray
    visibility: np.ndarray
    p_class: np.ndarray
    model: str
    timings: dict = field(default_factory=dict)

    @property
    def shape(self):
        return self.salience.shape

    def probability_of(self, name):
        """``(H, W)`` probability of the class ``name``, zeros if the model has none."""
        if name in self.class_names:
            return self.probabilities[..., self.class_names.index(name)]
        return np.zeros(self.salience.shape, np.float32)


def _check_positive(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value) or value <= 0:
        raise SalienceError(f"{name} must be a positive number, got {value!r}", field=name)
    return float(value)


def measure_salience(image, *, model="default", jnd=JND, jnd_spread=JND_SPREAD, seed=0):
    """Salience map and feature classes of a photo (seed 000 §2.2.1).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray
        RGB in [0, 1].  Not modified.
    model : str, path or SalienceModel, optional
        The classifier (:func:`painter.salience.load_model`); ``"default"``
        is the built-in model.
    jnd : float, optional
        The just noticeable difference ``τ`` in RGB units per pixel.
    jnd_spread : float, optional
        Its standard deviation ``σ``.
    seed : int or numpy.random.Generator, optional
        Picks the pixels that estimate the rarity eigenmodel.

    Returns
    -------
    SalienceResult

    Raises
    ------
    SalienceError
        For an unknown model or a non-positive ``jnd`` / ``jnd_spread``.
    ImageError
        For a bad image.
    """
    image = check_image(image)
    jnd = _check_positive(jnd, "jnd")
    jnd_spread = _check_positive(jnd_spread, "jnd_spread")
    model = load_model(model)
    rng = check_random_state(seed, name="seed")
    image = np.ascontiguousarray(image)
    t0 = time.perf_counter()
    p_rare, _ = rarity(image, rng=rng)
    t1 = time.perf_counter()
    p_visible = visibility(image, jnd=jnd, jnd_spread=jnd_spread)
    t2 = time.perf_counter()
    probs_all = _classify(model, image)
    t3 = time.perf_counter()
    probs = np.ascontiguousarray(probs_all[..., :-1])
    p_class = probs.max(axis=2)
    best = probs.argmax(axis=2).astype(np.int16)
    classes = np.where(p_class >= probs_all[..., -1], best, np.int16(-1)).astype(np.int16)
    sal = np.clip(p_rare * p_visible * p_class, 0.0, 1.0).astype(np.float32)
    return SalienceResult(salience=sal, probabilities=probs, classes=classes,
                          class_names=model.classes, rarity=p_rare, visibility=p_visible,
                          p_class=p_class.astype(np.float32), model=model.name,
                          timings={"rarity": t1 - t0, "visibility": t2 - t1,
                                   "classification": t3 - t2, "total": t3 - t0})


#: Pixels per band of rows of the classification (its features are 30 floats
#: per pixel: about 60 MB a band).
BAND_PIXELS = 1 << 19


def _classify(model, image):
    """Class probabilities ``(H, W, K + 1)``, band by band of rows.

    Each band is extended by the sampling window (4 rows) on both sides, so
    every pixel sees the same neighbours as in one pass over the image and
    the result is the same; memory stays bounded on big photos.
    """
    h, w = image.shape[:2]
    rows = max(16, BAND_PIXELS // w)
    out = None
    for r0 in range(0, h, rows):
        r1 = min(h, r0 + rows)
        a, b = max(0, r0 - WINDOW), min(h, r1 + WINDOW)
        probs = model.probabilities(model.features(image[a:b]))[r0 - a:r1 - a]
        if out is None:
            out = np.empty((h,) + probs.shape[1:], np.float32)
        out[r0:r1] = probs
    return out


def class_image(result, *, weighted=True):
    """An RGB picture of the classes (edge red, ridge green, corner blue, ...).

    Parameters
    ----------
    result : SalienceResult
    weighted : bool, optional
        Scale each pixel's colour by its salience (as the source's Fig. 3),
        so non-salient pixels are dark.

    Returns
    -------
    (H, W, 3) float32 ndarray in [0, 1]
    """
    colours = CLASS_COLOURS[np.arange(len(result.class_names)) % len(CLASS_COLOURS)]
    out = np.zeros(result.classes.shape + (3,), np.float32)
    salient = result.classes >= 0
    out[salient] = colours[result.classes[salient]]
    if weighted:
        s = result.salience
        out *= (s / max(float(s.max()), 1e-6))[..., None]
    return out
