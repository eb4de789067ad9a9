"""``POST /api/v1/tokens``: an API token for the requesting owner;
``DELETE /api/v1/tokens/current``: revoke the token of the request."""

from __future__ import annotations

from flask import Blueprint, jsonify

from ..http import ApiError
from ..identity import create_token, current_owner_id, revoke_token
from ..validation import read_json_object

__all__ = ["bp"]

bp = Blueprint("tokens", __name__)


@bp.post("/tokens")
def post_token():
    body = read_json_object(allow_empty=True)
    if body:
        field = next(iter(body))
        raise ApiError(400, "invalid_request", f"Unknown field {field!r}: a token "
                       "request takes no fields.", field=field)
    owner_id = current_owner_id()
    token = create_token(owner_id)
    return jsonify({"token": token, "owner_id": owner_id}), 201


@bp.delete("/tokens/current")
def delete_current_token():
    revoke_token()
    return "", 204
