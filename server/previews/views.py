"""``POST /api/v1/previews``: a painting request painted small, now; ``GET
/api/v1/images/{id}/thumbnails/{painter}/{preset}.png``: a preset painted from the
user's photo."""

from __future__ import annotations

import re

from flask import Blueprint, current_app, request

from ..http import bad_request, bad_value, blob_response, not_found, owned
from ..identity import current_owner_id
from ..models import Image
from ..paintings.design import painting_design
from ..paintings.painting import PaintingInputs
from ..paintings.validation import check_fit, check_stroke_budget, painting_parameters
from ..salience import service as salience
from ..salience.stored import engine_model
from ..validation import MAX_SIZE_RANGE, as_int, read_json_object, type_name
from .service import render_preview, thumbnail_png

__all__ = ["bp", "PREVIEW_FIELDS", "SESSION_PATTERN"]

bp = Blueprint("previews", __name__)

#: The fields of a preview request besides a painting request's.
PREVIEW_FIELDS = ("session", "size")
#: A preview stream's id, as the studio makes one per page.
SESSION_PATTERN = r"^[A-Za-z0-9_-]{1,64}$"


def _session(body):
    session = body.get("session", "default")
    if not isinstance(session, str) or not re.fullmatch(SESSION_PATTERN, session):
        raise bad_request(f"'session' must be 1-64 letters, digits, '-' or '_', not "
                          f"{session!r:.40}." if isinstance(session, str) else
                          f"'session' must be a string, not {type_name(session)}.", "session")
    return session


def _size(value, field):
    cfg = current_app.config
    lo, hi = 16, int(cfg["PREVIEW_MAX_SIZE"])
    size = as_int(value)
    if size is None:
        raise bad_request(f"'{field}' must be an integer, got {value!r:.40}.", field)
    if not lo <= size <= hi:
        raise bad_value(f"'{field}' must lie in [{lo}, {hi}], got {size}.", field)
    return size


@bp.post("/previews")
def post_preview():
    owner_id = current_owner_id()
    body = read_json_object()
    session = _session(body)
    size = _size(body.get("size", current_app.config["PREVIEW_SIZE"]), "size")
    params = painting_parameters({k: v for k, v in body.items() if k not in PREVIEW_FIELDS})
    image = owned(Image, params["image_id"], "image", field="image_id")
    design = painting_design(params, image)
    preview_size = min(size, params["max_size"])
    check_fit({**params, "max_size": preview_size}, image)
    check_stroke_budget(params["painter"], params["params"], design,
                        (image.height, image.width), preview_size)
    model = None
    if params["painter"] == salience.PAINTER:
        model = engine_model(*salience.resolve_model(owner_id,
                                                     params["salience_model"] or "default"))
    seed = params["seed"] if params["seed"] is not None else current_app.config["PREVIEW_SEED"]
    inputs = PaintingInputs(painter=params["painter"], params=params["params"], seed=seed,
                            max_size=params["max_size"], ordering=params["ordering"],
                            lighting=params["lighting"], design=design, salience_model=model)
    png = render_preview(owner_id, session, image, inputs, size)
    return blob_response(png, "image/png", cache_control="no-store")


@bp.get("/images/<image_id>/thumbnails/<painter>/<preset>.png")
def get_image_thumbnail(image_id, painter, preset):
    from painter.painters.registry import available_painters

    image = owned(Image, image_id, "image")
    spec = available_painters().get(painter)
    if spec is None or preset not in spec.presets:
        raise not_found("preset")
    text = request.args.get("max_size", str(current_app.config["DEFAULT_MAX_SIZE"]))
    max_size = int(text) if text.isdigit() and len(text) <= 5 else None
    lo, hi = MAX_SIZE_RANGE
    if max_size is None or not lo <= max_size <= hi:
        raise bad_value(f"'max_size' must be an integer in [{lo}, {hi}], got {text!r:.40}.",
                        "max_size")
    data, sha = thumbnail_png(current_owner_id(), image, spec.name, preset, max_size=max_size)
    return blob_response(data, "image/png", etag=sha, cache_control="private, max-age=86400")
