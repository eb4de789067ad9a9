"""What a painting request paints, at any size: the one path the worker's jobs and
the studio's previews (:mod:`server.previews`) share.

The layered painter paints through :func:`painter.studio.paint_designed`
(region styles, designed field); every other painter through the registry,
on the photo reduced to ``max_size``, with the designed field
(:func:`painter.studio.designed_field`) when it takes one and the painted maps
it takes (``weights``, ``density``) rasterised at that size.  The design is
always in the pixels of the stored photo; ``pixels`` may be a reduced copy of
it (a preview's), as long as it is at least ``max_size`` on its long side or
the photo itself.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..images.service import image_pixels
from ..regions.service import stored_region_map
from .painted import MAP_FIELDS, base_map
from .stored import LAYERED

__all__ = ["PaintingInputs", "paint_inputs", "design_inputs"]


@dataclass(frozen=True)
class PaintingInputs:
    """A painting's settings as a job stores them.

    ``params`` are the painter's full parameters (JSON), ``design`` what
    :func:`server.paintings.design.painting_design` made of the request (or
    None), ``salience_model`` the engine's model for the salience painter
    (None: the built-in one).
    """

    painter: str
    params: dict
    seed: int
    max_size: int
    ordering: str = "random"
    lighting: bool = True
    design: dict | None = None
    salience_model: object = None


def paint_inputs(db, image, inputs, *, progress=None, pixels=None):
    """Paint ``inputs`` of the photo ``image`` (an ``images`` row); returns the Painting.

    Parameters
    ----------
    db : Session
    image : server.models.Image
    inputs : PaintingInputs
    progress : callable, optional
        ``progress(fraction, stage)``; raising from it stops the engine.
    pixels : (H, W, 3) float32 ndarray, optional
        The photo, or a copy reduced to no less than ``inputs.max_size``;
        default the stored photo, decoded.
    """
    from painter.imageio import resize_to_max
    from painter.painters.registry import get_painter, paint_with
    from painter.regions import paint_weight_map
    from painter.studio import IMAGE_WEIGHT, designed_field, paint_designed
    from painter.style import Style

    spec = get_painter(inputs.painter)
    source_shape = (image.height, image.width)
    if progress is not None:
        progress(0.0, "loading")
    if pixels is None:
        pixels = image_pixels(image)
    if spec.name == LAYERED:
        return paint_designed(pixels, Style.from_dict(inputs.params), seed=inputs.seed,
                              max_size=inputs.max_size, ordering=inputs.ordering,
                              lighting=inputs.lighting, progress=progress,
                              source_shape=source_shape,
                              **design_inputs(db, inputs.design, image))
    options = {"ordering": inputs.ordering, "lighting": inputs.lighting}
    if inputs.salience_model is not None:
        options["salience_model"] = inputs.salience_model
    pixels = resize_to_max(pixels, inputs.max_size)
    design = inputs.design or {}
    if "field" in spec.options and design:
        if progress is not None:
            progress(0.02, "field design")
        field = designed_field(pixels, source_shape, elements=design.get("elements") or [],
                               zero_field_regions=design.get("zero_field_regions") or [],
                               image_weight=design.get("image_weight", IMAGE_WEIGHT))
        if field is not None:
            options["field"] = field
    for name in MAP_FIELDS:
        painted = design.get(name)
        if name in spec.options and painted:
            options[name] = paint_weight_map(pixels.shape[:2], painted["strokes"],
                                             base=base_map(db, painted, pixels.shape[:2]),
                                             source_shape=source_shape)
    return paint_with(spec, pixels, inputs.params, seed=inputs.seed, progress=progress,
                      **{k: v for k, v in options.items() if k in spec.options})


def design_inputs(db, design, image):
    """The stored region styles and field design of a painting, as
    :func:`painter.studio.paint_designed` takes them (at the image's size)."""
    from painter.studio import IMAGE_WEIGHT
    from painter.style import Style

    if not design:
        return {}
    regions = region_styles = None
    if design.get("labels_blob_id"):
        regions = stored_region_map(db, design["labels_blob_id"], (image.height, image.width))
        if design.get("regions"):
            region_styles = {int(k): Style.from_dict(v["style"])
                             for k, v in design["regions"]["styles"].items()}
    return {"regions": regions, "region_styles": region_styles,
            "feather": (design.get("regions") or {}).get("feather", 0),
            "image_weight": design.get("image_weight", IMAGE_WEIGHT),
            "elements": design.get("elements") or [],
            "zero_field_regions": design.get("zero_field_regions") or []}
