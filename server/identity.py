"""Who is asking: an anonymous session owner or the owner of an API token.

Browsers get a random owner id in Flask's signed session cookie on their first
request; programs send ``Authorization: Bearer <token>`` with a token from
``POST /api/v1/tokens``.  Only the SHA-256 of a token is stored.  The owner
row is written lazily, on the owner's first upload or token, so requests that
create nothing leave nothing behind.
"""

from __future__ import annotations

import hashlib
import secrets

from flask import g, request, session
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from .db import get_db, is_id, new_id
from .errors import ApiError
from .models import Owner, Token

__all__ = ["assign_session_owner", "current_owner_id", "ensure_owner", "create_token",
           "revoke_token"]

_SESSION_KEY = "owner"


def _hash_token(token):
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def _bearer_token():
    header = request.headers.get("Authorization")
    if header is None:
        return None
    scheme, _, token = header.partition(" ")
    if scheme.lower() != "bearer" or not token.strip():
        raise ApiError(401, "unauthorized",
                       "The Authorization header must be 'Bearer <token>'.",
                       headers={"WWW-Authenticate": 'Bearer realm="painterly"'})
    return token.strip()


def assign_session_owner():
    """``before_request`` hook: give a cookie-less browser its owner id."""
    if "Authorization" in request.headers:
        return
    value = session.get(_SESSION_KEY)
    if not is_id(value):
        session[_SESSION_KEY] = new_id()
        session.permanent = True


def current_owner_id():
    """The id of the requesting owner (cached on ``g``).

    Raises
    ------
    ApiError
        401 for a malformed or unknown bearer token.
    """
    if "owner_id" in g:
        return g.owner_id
    token = _bearer_token()
    if token is not None:
        owner_id = get_db().scalar(select(Token.owner_id)
                                   .where(Token.token_hash == _hash_token(token)))
        if owner_id is None:
            raise ApiError(401, "unauthorized", "The API token is not valid.",
                           headers={"WWW-Authenticate": 'Bearer error="invalid_token"'})
    else:
        assign_session_owner()
        owner_id = session[_SESSION_KEY]
    g.owner_id = owner_id
    return owner_id


def ensure_owner(owner_id):
    """Write the owner row if it does not exist yet (commits)."""
    db = get_db()
    if db.get(Owner, owner_id) is not None:
        return
    db.add(Owner(id=owner_id))
    try:
        db.commit()
    except IntegrityError:
        # Another request of the same owner wrote it first.
        db.rollback()


def create_token(owner_id):
    """Create an API token for ``owner_id``; returns the token text."""
    ensure_owner(owner_id)
    token = secrets.token_urlsafe(32)
    db = get_db()
    db.add(Token(id=new_id(), owner_id=owner_id, token_hash=_hash_token(token)))
    db.commit()
    return token


def revoke_token():
    """Delete the bearer token of the request (committed).

    Raises
    ------
    ApiError
        400 when the request carries no bearer token, 401 for an unknown one.
    """
    from sqlalchemy import delete

    token = _bearer_token()
    if token is None:
        raise ApiError(400, "invalid_request", "Send the token to revoke as "
                       "'Authorization: Bearer <token>'.")
    db = get_db()
    result = db.execute(delete(Token).where(Token.token_hash == _hash_token(token)))
    db.commit()
    if result.rowcount != 1:
        raise ApiError(401, "unauthorized", "The API token is not valid.",
                       headers={"WWW-Authenticate": 'Bearer error="invalid_token"'})
