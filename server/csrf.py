"""Cross-site request forgery: unsafe requests that ride on the session cookie
must come from the studio's own origin.

The session cookie is ``SameSite=Lax``, which keeps it off cross-*site*
requests but not off requests from another port or subdomain of the same site,
and a form POST (``text/plain``, no body at all) needs no CORS preflight.  So
every ``POST``/``PUT``/``PATCH``/``DELETE`` without an ``Authorization``
header (the only other way to be someone) is checked, the way browsers make
it possible:

1. ``Sec-Fetch-Site`` (every current browser sends it): ``same-origin`` or
   ``none`` (typed by the user) passes, ``same-site`` and ``cross-site`` are
   refused;
2. else ``Origin``: its host must be the request's ``Host`` or one of
   ``TRUSTED_ORIGINS`` (a proxy's public origin); ``null`` is refused;
3. a request with neither comes from no browser (curl, a script, a test
   client) and passes: no browser can be made to send it on a victim's
   behalf.

Refusals are 403 ``cross_site_request``.  Bearer-token requests are not
checked: a browser never adds that header by itself.
"""

from __future__ import annotations

from urllib.parse import urlsplit

from flask import current_app, request

from .errors import ApiError

__all__ = ["check_same_origin", "init_app", "SAFE_METHODS"]

SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS", "TRACE"})
_ALLOWED_FETCH_SITES = frozenset({"same-origin", "none"})


def _refuse(why):
    return ApiError(403, "cross_site_request",
                    f"Refused a cross-site request ({why}): the studio's session can only be "
                    "used from its own pages. Programs authenticate with "
                    "'Authorization: Bearer <token>'.")


def _trusted_hosts():
    hosts = {request.host.lower()}
    for origin in current_app.config.get("TRUSTED_ORIGINS") or ():
        hosts.add((urlsplit(origin).netloc or origin).lower())
    return hosts


def check_same_origin():
    """``before_request`` hook: 403 for a cookie-authenticated unsafe request
    from another origin (see the module docstring)."""
    if request.method in SAFE_METHODS or "Authorization" in request.headers:
        return
    site = request.headers.get("Sec-Fetch-Site")
    if site is not None:
        if site.strip().lower() not in _ALLOWED_FETCH_SITES:
            raise _refuse(f"Sec-Fetch-Site: {site[:40]}")
        return
    origin = request.headers.get("Origin")
    if origin is None:
        return
    host = urlsplit(origin.strip()).netloc.lower()
    if not host or host not in _trusted_hosts():
        raise _refuse(f"Origin: {origin[:80]}")


def init_app(app):
    app.before_request(check_same_origin)
