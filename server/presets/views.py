"""The presets with their full styles and parameter docs, and their thumbnails."""

from __future__ import annotations

from flask import Blueprint, jsonify, url_for

from ..http import blob_response, not_found

__all__ = ["bp"]

bp = Blueprint("presets", __name__)


@bp.get("/presets")
def get_presets():
    from painter.style import PRESETS, Style

    presets = [{**p.to_dict(),
                "thumbnail_url": url_for("api.presets.get_preset_thumbnail", name=p.name)}
               for p in PRESETS.values()]
    response = jsonify({"presets": presets, "parameters": Style.parameter_info()})
    response.headers["Cache-Control"] = "public, max-age=300"
    return response


@bp.get("/presets/<name>/thumbnail.png")
def get_preset_thumbnail(name):
    from painter.style import PRESETS

    from .thumbnails import thumbnail_png

    preset = PRESETS.get(name)
    if preset is None:
        raise not_found("preset")
    data, sha = thumbnail_png(preset)
    return blob_response(data, "image/png", etag=sha, cache_control="public, max-age=86400")
