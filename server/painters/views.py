"""``GET /api/v1/painters`` and ``GET /api/v1/painters/<name>``: every registered
painter as :meth:`painter.painters.registry.PainterSpec.to_dict` describes it."""

from __future__ import annotations

from flask import Blueprint, jsonify

from ..http import ApiError

__all__ = ["bp", "CACHE_CONTROL"]

bp = Blueprint("painters", __name__)

#: The painters change only with a new version: shared caches may keep them a while.
CACHE_CONTROL = "public, max-age=300"


def _cacheable(body):
    response = jsonify(body)
    response.headers["Cache-Control"] = CACHE_CONTROL
    return response


@bp.get("/painters")
def list_painters():
    from painter.painters.registry import available_painters

    return _cacheable({"painters": [spec.to_dict() for spec in available_painters().values()]})


@bp.get("/painters/<name>")
def get_painter(name):
    from painter.painters.registry import available_painters

    painters = available_painters()
    if name not in painters:
        raise ApiError(404, "not_found", f"No painter {name[:80]!r}; known painters: "
                       f"{', '.join(painters)}.")
    return _cacheable(painters[name].to_dict())
