"""The design inputs of a painting request: region styles over a segmentation of the
image, design elements, zero-field regions and painted maps (:mod:`.painted`).

Checked in two passes: the shape of the JSON (400, :func:`check_design_shape`,
with the rest of the request), then the values against the image and its
segmentation (422 / 404, :func:`painting_design`); what a job stores is the
result, with full styles and canonical elements.
"""

from __future__ import annotations

from ..db import get_db
from ..field.validation import check_elements, check_elements_shape, image_weight_field
from ..http import bad_request
from ..regions.service import load_region_map, owned_segmentation
from ..regions.validation import (
    check_id_list_shape,
    check_region_ids,
    check_region_styles_shape,
    feather_field,
    region_styles,
)
from ..validation import check_fields, type_name
from .painted import MAP_FIELDS, painted_maps

#: The photo's field weight when a request gives none (painter.studio.IMAGE_WEIGHT).
IMAGE_WEIGHT = 0.5

__all__ = ["check_design_shape", "design_parameters", "painting_design", "public_design"]

REGIONS_FIELDS = ("segmentation_id", "styles", "feather")


def check_design_shape(body):
    """The shape checks (400) of ``regions``, ``elements`` and ``zero_field_regions``.

    Returns
    -------
    dict or None
        The three fields as given (``regions`` None when absent), or None when
        the body has none of them.
    """
    if not any(key in body for key in ("regions", "elements", "zero_field_regions",
                                       "image_weight")):
        return None
    regions = body.get("regions")
    if regions is not None:
        if not isinstance(regions, dict):
            raise bad_request(f"'regions' must be an object with 'segmentation_id' and "
                              f"'styles', not {type_name(regions)}.", "regions")
        check_fields(regions, REGIONS_FIELDS, where="regions")
        for key in ("segmentation_id", "styles"):
            if key not in regions:
                raise bad_request(f"'regions.{key}' is required.", f"regions.{key}")
        if not isinstance(regions["segmentation_id"], str):
            raise bad_request("'regions.segmentation_id' must be a string, not "
                              f"{type_name(regions['segmentation_id'])}.",
                              "regions.segmentation_id")
        check_region_styles_shape(regions["styles"], "regions.styles")
        feather_field(regions, "regions.feather")
    elements = body.get("elements", [])
    check_elements_shape(elements)
    zero = body.get("zero_field_regions", [])
    check_id_list_shape(zero, "zero_field_regions")
    return {"regions": regions, "elements": elements, "zero_field_regions": zero,
            "image_weight": image_weight_field(body)}


def design_parameters(design, *, shape, region_map, preset, base_style):
    """The value checks (422) of the design inputs, given the segmentation.

    Parameters
    ----------
    design : dict
        From :func:`check_design_shape`.
    shape : (int, int)
        ``(H, W)`` of the image (element positions are in image pixels).
    region_map : RegionMap or None
        The segmentation named by ``design["regions"]``.
    preset : str
    base_style : Style or None
        The painting's preset and full style (the default of region entries;
        only read when there are regions).

    Returns
    -------
    dict
        ``{"regions": {"segmentation_id", "styles": {"<id>": {"preset", "style"}}}
        | None, "elements": [...], "zero_field_regions": [...]}`` with full
        styles and canonical elements.
    """
    labels = None if region_map is None else region_map.labels
    count = 1 if region_map is None else region_map.count
    regions = None
    if design["regions"] is not None:
        styles = region_styles(design["regions"]["styles"], count, name="regions.styles",
                               preset=preset, base_style=base_style)
        regions = {"segmentation_id": design["regions"]["segmentation_id"],
                   "styles": {str(rid): {"preset": name, "style": style.to_dict()}
                              for rid, (name, style) in sorted(styles.items())}}
        feather = feather_field(design["regions"], "regions.feather")
        if feather:
            regions["feather"] = feather
    elements = check_elements(design["elements"], shape, labels)
    zero = check_region_ids(design["zero_field_regions"], count, "zero_field_regions")
    out = {"regions": regions, "elements": elements, "zero_field_regions": zero}
    if design.get("image_weight", IMAGE_WEIGHT) != IMAGE_WEIGHT:
        out["image_weight"] = design["image_weight"]
    return out


def painting_design(params, image):
    """Check a painting request's design inputs against its image (404 / 422).

    ``params`` is :func:`server.paintings.validation.painting_parameters`' answer.

    Returns
    -------
    dict or None
        What :func:`server.paintings.service.create_job` stores as ``Job.design``: the
        checked inputs (full styles, canonical elements) plus
        ``labels_blob_id``, the label PNG the job paints with (so later
        edits of the segmentation do not change a queued painting), and the
        checked painted maps (``weights``, ``density``) by name.
    """
    from painter.style import Style

    design = params.get("design")
    maps = painted_maps(params.get("maps") or {}, image)
    if design is None:
        return maps or None
    region_map = seg = None
    if design["regions"] is not None:
        seg = owned_segmentation(image, design["regions"]["segmentation_id"],
                                 field="regions.segmentation_id")
        region_map = load_region_map(get_db(), seg)
    # Region styles (the layered painter's) start from the painting's style.
    base_style = Style.from_dict(params["params"]) if design["regions"] is not None else None
    out = design_parameters(design, shape=(image.height, image.width), region_map=region_map,
                            preset=params["preset"], base_style=base_style)
    if not (out["regions"] or out["elements"] or out["zero_field_regions"]):
        return maps or None
    out["labels_blob_id"] = None if seg is None else seg.blob_id
    return {**out, **maps}


def public_design(design):
    """The design inputs as shown in a painting's ``parameters`` (painted maps null
    when not given)."""
    design = design or {}
    return {"regions": design.get("regions"), "elements": design.get("elements", []),
            "zero_field_regions": design.get("zero_field_regions", []),
            "image_weight": design.get("image_weight", IMAGE_WEIGHT),
            **{name: design.get(name) for name in MAP_FIELDS}}
