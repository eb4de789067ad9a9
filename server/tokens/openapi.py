"""OpenAPI of the tokens feature (``POST /api/v1/tokens``)."""

from __future__ import annotations

from ..schema import ID, errors, json_content, ok, ref

__all__ = ["schemas", "paths"]


def schemas():
    return {
        "Token": {"type": "object", "required": ["token", "owner_id"],
                  "properties": {"token": {"type": "string",
                                           "description": "Send as 'Authorization: Bearer "
                                                          "<token>'."},
                                 "owner_id": ID}},
        "TokenRequest": {"type": "object", "additionalProperties": False, "properties": {}},
    }


def paths():
    return {
        "/api/v1/tokens": {"post": {
            "operationId": "createToken", "tags": ["identity"],
            "summary": "Create an API token for the requesting owner (a new owner for a "
                       "request with no session and no token).",
            "requestBody": {"required": False, "content": json_content(ref("TokenRequest"))},
            "responses": {**ok("The token (shown only once).", ref("Token"), 201),
                          **errors(400, 413, 415)}}},
        "/api/v1/tokens/current": {"delete": {
            "operationId": "revokeToken", "tags": ["identity"],
            "summary": "Revoke the bearer token this request is sent with.",
            "responses": {"204": {"description": "Revoked."}, **errors(400)}}},
    }
