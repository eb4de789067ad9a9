"""Checks of project requests: the document (:func:`painter.project.parse_project`,
400 naming the field), its name, and the resources it names (the owner's, 404 / 422)."""

from __future__ import annotations

import json

from flask import current_app

from ..http import ApiError, bad_request, bad_value, is_id
from ..validation import check_fields, type_name

__all__ = ["CREATE_FIELDS", "PATCH_FIELDS", "check_document", "check_name", "project_error"]

PATCH_FIELDS = ("name", "document", "job_id", "revision")
CREATE_FIELDS = ("image_id", "name", "document")


def project_error(exc, *, status=400, prefix="document"):
    """A :class:`painter.project.ProjectError` as an API error naming the field."""
    field = f"{prefix}.{exc.field}" if prefix and exc.field else (exc.field or prefix or None)
    code = "invalid_project" if status == 400 else "invalid_value"
    return ApiError(status, code, f"The project is not valid: {exc}", field=field)


def check_name(value, field="name"):
    """A project name: a non-empty string of at most 200 characters (stripped)."""
    from painter.project import MAX_NAME_LENGTH

    if not isinstance(value, str):
        raise bad_request(f"'{field}' must be a string, not {type_name(value)}.", field)
    name = value.strip()
    if not name:
        raise bad_value(f"'{field}' must not be empty.", field)
    if len(name) > MAX_NAME_LENGTH:
        raise bad_value(f"'{field}' is longer than {MAX_NAME_LENGTH} characters.", field)
    return name


def check_document(document, *, name=None):
    """Check a saved document (no photo, no labels: the server keeps those).

    Parameters
    ----------
    document : object
        The request's ``document``; ``format`` and ``version`` may be left out.
    name : str, optional
        The project's name, written into the stored document.

    Returns
    -------
    (painter.project.Project, dict)
        The parsed project and the document as stored.
    """
    from painter.project import FORMAT, VERSION, ProjectError, parse_project

    if not isinstance(document, dict):
        raise bad_request(f"'document' must be an object, not {type_name(document)}.",
                          "document")
    document = {"format": FORMAT, "version": VERSION, **document}
    if name is not None:
        document["name"] = name
    for key in ("photo",):
        if (document.get(key) or {}).get("data") is not None:
            raise bad_request("A saved document does not carry the photo's bytes: the "
                              "project's image holds them (import a file with "
                              "POST /api/v1/projects/import).", f"document.{key}.data")
    if (document.get("regions") or {}).get("labels") is not None:
        raise bad_request("A saved document does not carry region labels: "
                          "'regions.segmentation_id' names them.", "document.regions.labels")
    limit = current_app.config["MAX_PROJECT_LENGTH"]
    try:
        size = len(json.dumps(document, separators=(",", ":"), allow_nan=False))
    except ValueError:
        raise bad_request("The document holds NaN or an infinity, which JSON has no "
                          "number for.", "document") from None
    if size > limit:
        raise ApiError(413, "too_large", f"A project's document may have at most {limit:,} "
                       f"bytes, this one has {size:,}.", field="document")
    try:
        project = parse_project(document)
    except ProjectError as exc:
        raise project_error(exc) from None
    seg = (project.regions or {}).get("segmentation_id")
    if seg is not None and not is_id(seg):
        raise bad_request("'document.regions.segmentation_id' is not an id.",
                          "document.regions.segmentation_id")
    return project, project.document


def check_patch(body):
    """The fields of a PATCH body (400 for unknown ones or wrong types)."""
    check_fields(body, PATCH_FIELDS)
    if "job_id" in body and body["job_id"] is not None and not is_id(body["job_id"]):
        raise bad_request("'job_id' must be a painting id or null.", "job_id")
    if "revision" in body and (not isinstance(body["revision"], int)
                               or isinstance(body["revision"], bool)):
        raise bad_request("'revision' must be an integer.", "revision")
    return body
