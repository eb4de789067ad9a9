"""``/api/v1/projects``: list, create, get, save (PATCH), duplicate, delete, export and
import studio projects, and the project format's JSON Schema."""

from __future__ import annotations

import json
import re

from flask import Blueprint, current_app, jsonify, url_for

from ..http import bad_request, iso, owned
from ..identity import current_owner_id
from ..models import Image
from ..quotas import check_storage_quota
from ..validation import check_fields, read_json_object
from . import service
from .validation import CREATE_FIELDS, check_name, check_patch

__all__ = ["bp", "project_resource", "project_summary"]

bp = Blueprint("projects", __name__)


def _thumbnail(project, paintings):
    done = [job for job in paintings if job.status == "done"]
    if done:
        return url_for("api.paintings.get_painting_png", painting_id=done[-1].id)
    return url_for("api.images.get_image_content", image_id=project.image_id)


def project_summary(project, paintings=None):
    """A project as listed: name, photo, thumbnail, dates and links."""
    paintings = service.project_paintings(project) if paintings is None else paintings
    return {"id": project.id, "name": project.name, "image_id": project.image_id,
            "revision": project.revision, "job_id": project.job_id,
            "thumbnail_url": _thumbnail(project, paintings),
            "painting_count": len(paintings),
            "created_at": iso(project.created_at), "updated_at": iso(project.updated_at),
            "url": url_for("api.projects.get_project", project_id=project.id),
            "export_url": url_for("api.projects.export_project_view", project_id=project.id),
            "studio_url": url_for("pages.project_page", project_id=project.id)}


def project_resource(project):
    """A project with its document and the paintings it lists (id, status, PNG link)."""
    paintings = service.project_paintings(project)
    return {**project_summary(project, paintings), "document": project.document,
            "paintings": [{"id": job.id, "status": job.status,
                           "created_at": iso(job.created_at),
                           "url": url_for("api.paintings.get_painting", painting_id=job.id),
                           "png_url": url_for("api.paintings.get_painting_png",
                                              painting_id=job.id)}
                          for job in paintings]}


def _created(project):
    response = jsonify(project_resource(project))
    response.status_code = 201
    response.headers["Location"] = url_for("api.projects.get_project", project_id=project.id)
    return response


@bp.get("/projects")
def list_projects():
    return jsonify({"projects": [project_summary(p)
                                 for p in service.owner_projects(current_owner_id())]})


@bp.post("/projects")
def post_project():
    body = read_json_object(limit=current_app.config["MAX_PROJECT_LENGTH"])
    check_fields(body, CREATE_FIELDS)
    if "image_id" not in body:
        raise bad_request("'image_id' is required: the photo of the project.", "image_id")
    image = owned(Image, body["image_id"], "image", "image_id")
    name = check_name(body.get("name", "Untitled"))
    check_storage_quota(image.owner_id)
    return _created(service.create_project(image.owner_id, image, name=name,
                                           document=body.get("document")))


@bp.post("/projects/import")
def import_project_view():
    body = read_json_object(limit=current_app.config["MAX_CONTENT_LENGTH"])
    return _created(service.import_project(current_owner_id(), body))


@bp.get("/projects/schema.json")
def get_project_schema():
    from painter.project import PROJECT_SCHEMA

    response = jsonify(PROJECT_SCHEMA)
    response.headers["Cache-Control"] = "public, max-age=300"
    return response


@bp.get("/projects/<project_id>")
def get_project(project_id):
    return jsonify(project_resource(service.owned_project(project_id)))


@bp.patch("/projects/<project_id>")
def patch_project(project_id):
    project = service.owned_project(project_id)
    body = check_patch(read_json_object(limit=current_app.config["MAX_PROJECT_LENGTH"]))
    name = check_name(body["name"]) if "name" in body else None
    saved = service.save_project(project, name=name, document=body.get("document"),
                                 job_id=body.get("job_id", ...),
                                 revision=body.get("revision"))
    return jsonify(project_resource(saved))


@bp.delete("/projects/<project_id>")
def delete_project_view(project_id):
    """Delete the project with its photo, regions and paintings (those no other project
    of the same photo uses)."""
    service.remove_project(service.owned_project(project_id))
    return "", 204


@bp.post("/projects/<project_id>/duplicate")
def duplicate_project_view(project_id):
    project = service.owned_project(project_id)
    body = read_json_object(allow_empty=True)
    check_fields(body, ("name",))
    name = check_name(body["name"]) if "name" in body else None
    check_storage_quota(project.owner_id)
    return _created(service.duplicate_project(project, name=name))


def _file_name(name):
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.") or "project"
    return f"{stem[:80]}.painterly.json"


@bp.get("/projects/<project_id>/export")
def export_project_view(project_id):
    project = service.owned_project(project_id)
    body = json.dumps(service.export_project(project), separators=(",", ":"))
    response = current_app.response_class(body, mimetype="application/json")
    response.headers["Content-Disposition"] = f'attachment; filename="{_file_name(project.name)}"'
    response.headers["Cache-Control"] = "no-store"
    return response
