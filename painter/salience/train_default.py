"""Train the built-in salience model ``default`` (``painter/salience/data/default.npz``).

Run from the repository: ``python -m painter.salience.train_default [-o FILE]``.

The photos are public: scikit-image's astronaut, camera, coffee, chelsea and
rocket (``skimage.data``, shipped with scikit-image) and
``tests/data/grace_hopper.jpg``, each shrunk to at most :data:`SIZE` px.  Their
masks come from this rule (:func:`rule_mask`), on the luminance:

* **corner**: Harris corners (``corner_harris``, σ = 1.5) that are peaks at
  least 6 px apart with at least 10 % of the largest response
  (``corner_peaks``), with their 4-neighbours;
* **ridge**: the skeleton of the pixels where the Sato tubeness (σ = 1 and
  1.5, bright and dark lines) is in the top 3 % of the image and above 0.02,
  not within 3 px of a corner;
* **edge**: Canny edges (σ = 2) grown by one pixel (3 x 3), not within 3 px
  of a ridge or a corner;
* **not salient**: pixels more than 5 px from every Canny edge (σ = 1),
  ridge and corner;
* everything else unlabelled.

Then :func:`painter.salience.train_model` with 8 clusters per class,
3000 examples per class and photo, seed 0.  The result is deterministic.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import ndimage
from skimage import data, feature, filters, morphology, transform

from ..imageio import load_image, to_float
from ._model import NOT_SALIENT, train_model

__all__ = ["rule_mask", "training_images", "train_default", "SIZE", "PHOTOS"]

#: Longest side of the training photos.
SIZE = 256
#: scikit-image photos used, besides tests/data/grace_hopper.jpg.
PHOTOS = ("astronaut", "camera", "coffee", "chelsea", "rocket")
CLASSES = ("edge", "ridge", "corner")
_REPO = Path(__file__).resolve().parents[2]


def _shrink(image):
    h, w = image.shape[:2]
    scale = SIZE / max(h, w)
    if scale < 1:
        image = transform.resize(image, (round(h * scale), round(w * scale)),
                                 anti_aliasing=True)
    return np.clip(image, 0, 1).astype(np.float32)


def training_images():
    """The training photos: (name, (H, W, 3) float32) pairs."""
    out = []
    for name in PHOTOS:
        img = to_float(getattr(data, name)())
        if img.ndim == 2:
            img = np.repeat(img[..., None], 3, axis=2)
        out.append((name, _shrink(img[..., :3])))
    hopper = _REPO / "tests" / "data" / "grace_hopper.jpg"
    out.append(("grace_hopper", _shrink(load_image(str(hopper)))))
    return out


def rule_mask(image):
    """The documented label mask of a photo (see the module docstring).

    Parameters
    ----------
    image : (H, W, 3) float32 ndarray

    Returns
    -------
    (H, W) uint8 ndarray
        0 unlabelled, 1 not salient, 2 edge, 3 ridge, 4 corner.
    """
    gray = image @ np.array([0.299, 0.587, 0.114], np.float32)
    response = feature.corner_harris(gray, sigma=1.5)
    peaks = feature.corner_peaks(response, min_distance=6, threshold_rel=0.1)
    corner = np.zeros(gray.shape, bool)
    if len(peaks):
        corner[peaks[:, 0], peaks[:, 1]] = True
    near_corner = ndimage.distance_transform_edt(~corner) if corner.any() \
        else np.full(gray.shape, np.inf)
    corner_disc = near_corner <= 1
    tube = np.maximum(filters.sato(gray, sigmas=(1, 1.5), black_ridges=True),
                      filters.sato(gray, sigmas=(1, 1.5), black_ridges=False))
    ridge = morphology.skeletonize((tube >= np.percentile(tube, 97)) & (tube > 0.02))
    ridge &= near_corner > 3
    near_ridge = ndimage.distance_transform_edt(~ridge) if ridge.any() \
        else np.full(gray.shape, np.inf)
    edge = ndimage.binary_dilation(feature.canny(gray, sigma=2))
    edge &= (near_ridge > 3) & (near_corner > 3)
    anything = feature.canny(gray, sigma=1) | ridge | corner
    far = ndimage.distance_transform_edt(~anything) > 5
    mask = np.zeros(gray.shape, np.uint8)
    mask[far] = NOT_SALIENT
    mask[edge] = 2
    mask[ridge] = 3
    mask[corner_disc] = 4
    return mask


def train_default():
    """The ``default`` :class:`~painter.salience.SalienceModel`."""
    pairs = training_images()
    images = [img for _, img in pairs]
    masks = [rule_mask(img) for img in images]
    return train_model(images, masks, classes=CLASSES, name="default", clusters=8,
                       samples=3000, seed=0)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output",
                        default=str(Path(__file__).with_name("data") / "default.npz"))
    args = parser.parse_args(argv)
    model = train_default()
    model.save(args.output)
    print(f"wrote {model!r} (bandwidth {model.bandwidth:.4f}) to {args.output}")


if __name__ == "__main__":
    main()
