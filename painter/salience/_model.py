"""Operator 3 of seed 000 §2.2.1: a trainable classifier of salient features.

A :class:`SalienceModel` holds, for each named class (``edge``, ``ridge``,
``corner`` or any a user names) and for "not salient", a few cluster centres
of the ring features (:func:`painter.salience._features.ring_features`) of
examples painted as masks on photos (:func:`train_model`).  A pixel's
probability of each class is a soft nearest-centre vote::

    p_c ∝ exp(-min_j |f - m_cj|² / (2 h²))      (normalised over the classes
                                               and "not salient")

with ``h`` the model's bandwidth (the median distance of the training
examples to their own class's nearest centre).  ``P_class`` is the largest
probability of a salient class.

Masks: one ``(H, W)`` integer label image per photo, of its size: 0 =
unlabelled (ignored), 1 = not salient, ``2 + k`` = class ``k`` of
``classes``.  As PNG (the CLI) a single-channel 8-bit image of those values.

Serialisation: :meth:`SalienceModel.to_bytes` is an ``.npz`` (plain arrays,
no pickle; :meth:`from_bytes` loads with ``allow_pickle=False``);
:meth:`to_json` the same fields as JSON.  Built-in models are named in
:data:`BUILTIN_MODELS` and ship as ``.npz`` files in ``painter/salience/data``.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from importlib import resources

import numba
import numpy as np
from numba import prange

from ..errors import PainterError
from ..imageio import check_image
from ..rng import check_random_state
from ._features import FEATURE_EPS, HARMONICS, feature_size, ring_features

__all__ = ["SalienceError", "SalienceModel", "train_model", "load_model", "BUILTIN_MODELS",
           "MODEL_FORMAT", "MODEL_VERSION", "NOT_SALIENT", "UNLABELLED"]

MODEL_FORMAT = "painterly.salience-model"
MODEL_VERSION = 1
#: Mask values: 0 is unlabelled, 1 "not salient", 2 + k class k.
UNLABELLED, NOT_SALIENT = 0, 1
#: Built-in models: name -> file in painter/salience/data.
BUILTIN_MODELS = {"default": "default.npz"}


class SalienceError(PainterError, ValueError):
    """A bad salience model, training input or salience parameter.

    Attributes
    ----------
    field : str or None
        Name of the offending argument.
    """

    def __init__(self, message, *, field=None):
        super().__init__(message)
        self.field = field


@dataclass(frozen=True, eq=False)
class SalienceModel:
    """A trained feature classifier.

    Attributes
    ----------
    name : str
    classes : tuple of str
        The salient classes, in order (class ``k`` is mask value ``2 + k``).
    centres : (C, D) float32 ndarray
        Cluster centres of the training features, ``D = 5 * harmonics``.
    labels : (C,) int32 ndarray
        Class of each centre: ``k`` for ``classes[k]``, ``len(classes)`` for
        "not salient".
    bandwidth : float
        ``h`` of the soft vote.
    harmonics : int
    eps : float
        The features' normalising floor.
    """

    name: str
    classes: tuple
    centres: np.ndarray
    labels: np.ndarray
    bandwidth: float
    harmonics: int = HARMONICS
    eps: float = FEATURE_EPS

    def __post_init__(self):
        classes = tuple(str(c) for c in self.classes)
        object.__setattr__(self, "classes", classes)
        centres = np.ascontiguousarray(self.centres, np.float32)
        labels = np.ascontiguousarray(self.labels, np.int32)
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "labels", labels)
        if not classes or len(set(classes)) != len(classes) or not all(classes):
            raise SalienceError(f"a model needs distinct, non-empty class names, got "
                                f"{list(classes)!r}", field="classes")
        if centres.ndim != 2 or centres.shape[1] != feature_size(int(self.harmonics)):
            raise SalienceError(f"model centres must have shape (C, "
                                f"{feature_size(int(self.harmonics))}), got {centres.shape}",
                                field="centres")
        if labels.shape != (len(centres),) or labels.min(initial=0) < 0 \
                or labels.max(initial=0) > len(classes):
            raise SalienceError("model labels must name a class (0..K) for every centre",
                                field="labels")
        present = set(labels.tolist())
        missing = [n for k, n in enumerate(classes + ("not salient",)) if k not in present]
        if missing:
            raise SalienceError(f"model has no centre for class {missing[0]!r}",
                                field="labels")
        if not (np.isfinite(self.bandwidth) and self.bandwidth > 0):
            raise SalienceError(f"model bandwidth must be positive, got {self.bandwidth!r}",
                                field="bandwidth")
        if not np.all(np.isfinite(centres)):
            raise SalienceError("model centres must be finite", field="centres")

    # ------------------------------------------------------------ use
    def features(self, image):
        """The ring features this model reads: ``(H, W, D)`` float32."""
        return ring_features(image, harmonics=self.harmonics, eps=self.eps)

    def probabilities(self, features):
        """Class probabilities of feature vectors.

        Parameters
        ----------
        features : (..., D) float32 ndarray

        Returns
        -------
        (..., K + 1) float32 ndarray
            One column per class, then "not salient"; rows sum to 1.
        """
        shape = features.shape[:-1]
        f = np.ascontiguousarray(features, np.float32).reshape(-1, features.shape[-1])
        c = self.centres
        # |f - c|² = |f|² - 2 f·c + |c|², the cross term by one matrix product
        cross = f @ c.T
        out = np.empty((len(f), len(self.classes) + 1), np.float32)
        _vote(f, cross, np.einsum("cd,cd->c", c, c), self.labels,
              np.float32(0.5 / self.bandwidth ** 2), out)
        return out.reshape(shape + (len(self.classes) + 1,))

    # ------------------------------------------------------------ serialisation
    def _meta(self):
        return {"format": MODEL_FORMAT, "version": MODEL_VERSION, "name": self.name,
                "classes": list(self.classes), "bandwidth": float(self.bandwidth),
                "harmonics": int(self.harmonics), "eps": float(self.eps)}

    def to_bytes(self):
        """The model as ``.npz`` bytes (no pickled objects)."""
        buf = io.BytesIO()
        meta = np.frombuffer(json.dumps(self._meta()).encode("utf-8"), np.uint8)
        np.savez_compressed(buf, meta=meta, centres=self.centres, labels=self.labels)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data):
        """Read :meth:`to_bytes` output.

        Raises
        ------
        SalienceError
            If the bytes are not a salience model.
        """
        try:
            with np.load(io.BytesIO(bytes(data)), allow_pickle=False) as z:
                meta = json.loads(bytes(z["meta"]).decode("utf-8"))
                centres, labels = z["centres"], z["labels"]
        except Exception as exc:       # zip, key, JSON and decode errors alike
            raise SalienceError(f"not a salience model file: {exc}", field="model") from None
        return cls._from_meta(meta, centres, labels)

    def to_json(self):
        """The model as JSON text (the same fields as :meth:`to_bytes`)."""
        return json.dumps({**self._meta(), "centres": self.centres.tolist(),
                           "labels": self.labels.tolist()})

    @classmethod
    def from_json(cls, text):
        """Read :meth:`to_json` output; a :class:`SalienceError` if it is not one."""
        try:
            data = json.loads(text)
            centres = np.asarray(data["centres"], np.float32)
            labels = np.asarray(data["labels"], np.int32)
        except (ValueError, TypeError, KeyError) as exc:
            raise SalienceError(f"not a salience model JSON: {exc}", field="model") from None
        return cls._from_meta(data, centres, labels)

    @classmethod
    def _from_meta(cls, meta, centres, labels):
        if not isinstance(meta, dict) or meta.get("format") != MODEL_FORMAT:
            raise SalienceError("not a salience model (format is not "
                                f"{MODEL_FORMAT!r})", field="model")
        if meta.get("version") != MODEL_VERSION:
            raise SalienceError(f"unsupported salience model version {meta.get('version')!r}",
                                field="model")
        try:
            return cls(name=str(meta["name"]), classes=tuple(meta["classes"]),
                       centres=centres, labels=labels, bandwidth=float(meta["bandwidth"]),
                       harmonics=int(meta["harmonics"]), eps=float(meta["eps"]))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, SalienceError):
                raise
            raise SalienceError(f"bad salience model: {exc}", field="model") from None

    def save(self, path):
        """Write :meth:`to_bytes` to ``path``."""
        with open(path, "wb") as fh:
            fh.write(self.to_bytes())

    def __repr__(self):
        return (f"SalienceModel({self.name!r}, classes={list(self.classes)}, "
                f"{len(self.centres)} centres)")


def load_model(model="default"):
    """A model by built-in name, ``.npz`` / ``.json`` path, or as it is.

    Parameters
    ----------
    model : str, os.PathLike or SalienceModel
        A name of :data:`BUILTIN_MODELS`, or a path to a file written by
        :meth:`SalienceModel.save` (``.npz``) or holding :meth:`to_json`.

    Raises
    ------
    SalienceError
        Naming the value, for an unknown name, a missing or unreadable file.
    """
    if isinstance(model, SalienceModel):
        return model
    if not isinstance(model, (str, os.PathLike)):
        raise SalienceError(f"a salience model must be a name, a path or a SalienceModel, "
                            f"got {model!r:.60}", field="model")
    key = os.fspath(model)
    if key in BUILTIN_MODELS:
        data = resources.files(__package__).joinpath("data", BUILTIN_MODELS[key]).read_bytes()
        return SalienceModel.from_bytes(data)
    if not os.path.isfile(key):
        raise SalienceError(f"unknown salience model {key!r}: not a built-in model "
                            f"({', '.join(BUILTIN_MODELS)}) nor a file", field="model")
    try:
        with open(key, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise SalienceError(f"cannot read salience model {key!r}: {exc.strerror}",
                            field="model") from None
    try:
        if key.lower().endswith(".json"):
            return SalienceModel.from_json(data.decode("utf-8"))
        return SalienceModel.from_bytes(data)
    except (SalienceError, UnicodeDecodeError) as exc:
        raise SalienceError(f"salience model {key!r}: {exc}", field="model") from None


@numba.njit(cache=True, nogil=True, parallel=True)
def _vote(f, cross, c2, labels, inv2h2, out):
    n, d = f.shape
    k_all = out.shape[1]
    chunk = 4096
    for part in prange((n + chunk - 1) // chunk):
        best = np.empty(k_all)
        for i in range(part * chunk, min(n, (part + 1) * chunk)):
            f2 = 0.0
            for j in range(d):
                f2 += f[i, j] * f[i, j]
            best[:] = np.inf
            for c in range(cross.shape[1]):
                s = max(f2 - 2.0 * cross[i, c] + c2[c], 0.0)
                if s < best[labels[c]]:
                    best[labels[c]] = s
            low = best.min()
            total = 0.0
            for k in range(k_all):
                best[k] = np.exp(-(best[k] - low) * inv2h2)
                total += best[k]
            for k in range(k_all):
                out[i, k] = best[k] / total


def _kmeans(x, k, rng, iterations=25):
    """Lloyd's k-means with k-means++ seeding; ``(k', D)`` centres, ``k' <= k``."""
    n = len(x)
    k = min(k, n)
    centres = [x[rng.integers(n)]]
    d2 = ((x - centres[0]) ** 2).sum(axis=1)
    for _ in range(1, k):
        total = d2.sum()
        if total <= 0:
            break
        centres.append(x[rng.choice(n, p=d2 / total)])
        d2 = np.minimum(d2, ((x - centres[-1]) ** 2).sum(axis=1))
    c = np.array(centres, np.float64)
    for _ in range(iterations):
        dist = (x * x).sum(1)[:, None] - 2 * x @ c.T + (c * c).sum(1)[None, :]
        nearest = dist.argmin(axis=1)
        new = c.copy()
        for j in range(len(c)):
            members = x[nearest == j]
            if len(members):
                new[j] = members.mean(axis=0)
        if np.allclose(new, c):
            break
        c = new
    return c


def train_model(images, masks, *, classes=("edge", "ridge", "corner"), name="custom",
                clusters=8, samples=3000, seed=0):
    """Train a :class:`SalienceModel` from photos with painted label masks.

    Parameters
    ----------
    images : sequence of (H_i, W_i, 3) float32 ndarray
    masks : sequence of (H_i, W_i) int ndarray
        One per image, of its size: 0 unlabelled, 1 not salient, ``2 + k``
        class ``k`` of ``classes``.
    classes : sequence of str, optional
        Names of the salient classes.
    name : str, optional
    clusters : int, optional
        Cluster centres per class (fewer if a class has fewer examples).
    samples : int, optional
        Examples per class and image, drawn at random from its mask.
    seed : int or numpy.random.Generator, optional

    Returns
    -------
    SalienceModel

    Raises
    ------
    SalienceError
        Naming the value: no images, a count mismatch, a mask of the wrong
        size or with a value above ``1 + len(classes)``, a class (or "not
        salient") with no example.
    """
    rng = check_random_state(seed, name="seed")
    classes = tuple(classes)
    images, masks = list(images), list(masks)
    if not images:
        raise SalienceError("training needs at least one image", field="images")
    if len(images) != len(masks):
        raise SalienceError(f"training needs one mask per image, got {len(images)} images "
                            f"and {len(masks)} masks", field="masks")
    for what, v in (("clusters", clusters), ("samples", samples)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise SalienceError(f"{what} must be a positive integer, got {v!r}", field=what)
    if not classes:
        raise SalienceError("training needs at least one salient class", field="classes")
    k_all = len(classes) + 1          # salient classes, then not salient (index K)
    per_class = [[] for _ in range(k_all)]
    for i, (image, mask) in enumerate(zip(images, masks)):
        image = check_image(image)
        mask = np.asarray(mask)
        if mask.shape != image.shape[:2]:
            raise SalienceError(f"mask {i} has shape {mask.shape}, but image {i} is "
                                f"{image.shape[:2]}", field="masks")
        if not np.issubdtype(mask.dtype, np.integer):
            raise SalienceError(f"mask {i} must hold integer labels, got dtype {mask.dtype}",
                                field="masks")
        top = int(mask.max(initial=0))
        if top > 1 + len(classes) or int(mask.min(initial=0)) < 0:
            bad = top if top > 1 + len(classes) else int(mask.min())
            raise SalienceError(f"mask {i} holds the value {bad}; values are 0 (unlabelled), "
                                f"1 (not salient) and 2..{1 + len(classes)} for "
                                f"{', '.join(classes)}", field="masks")
        feats = None
        for value in range(1, 2 + len(classes)):
            where = np.flatnonzero(mask.ravel() == value)
            if not len(where):
                continue
            if feats is None:
                feats = ring_features(image).reshape(-1, feature_size())
            if len(where) > samples:
                where = np.sort(rng.choice(where, size=samples, replace=False))
            k = len(classes) if value == NOT_SALIENT else value - 2
            per_class[k].append(feats[where].astype(np.float64))
    centres, labels, spreads = [], [], []
    for k in range(k_all):
        if not per_class[k]:
            what = "not salient" if k == len(classes) else classes[k]
            raise SalienceError(f"no training example of class {what!r} in any mask",
                                field="masks")
        x = np.concatenate(per_class[k])
        c = _kmeans(x, clusters, rng)
        dist = (x * x).sum(1)[:, None] - 2 * x @ c.T + (c * c).sum(1)[None, :]
        spreads.append(np.sqrt(np.maximum(dist.min(axis=1), 0)))
        centres.append(c)
        labels.append(np.full(len(c), k, np.int32))
    bandwidth = max(float(np.median(np.concatenate(spreads))), 1e-3)
    return SalienceModel(name=str(name), classes=classes, centres=np.concatenate(centres),
                         labels=np.concatenate(labels), bandwidth=bandwidth)
