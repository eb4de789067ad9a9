"""OpenAPI of the projects feature: saved studio projects and their file format."""

from __future__ import annotations

from ..schema import ID, LOCATION, errors, id_param, json_content, ok, ref

__all__ = ["paths", "schemas"]

_TIME = {"type": "string", "format": "date-time"}


def schemas():
    from painter.project import PROJECT_SCHEMA

    document = {k: v for k, v in PROJECT_SCHEMA.items() if k not in ("$schema", "$id")}
    document = {**document, "required": [],
                "description": "The studio's document of a project: the project file's "
                               "fields without the photo's and the labels' bytes (the "
                               "project's image and 'regions.segmentation_id' hold them). "
                               "'format' and 'version' may be left out."}
    summary_props = {
        "id": ID, "name": {"type": "string"}, "image_id": ID,
        "revision": {"type": "integer", "description": "Grows by one at every save."},
        "job_id": {"type": ["string", "null"], "description": "The painting running when "
                   "the studio last saved (a reload follows it)."},
        "thumbnail_url": {"type": "string", "description": "The latest finished painting's "
                          "PNG, else the photo."},
        "painting_count": {"type": "integer"},
        "created_at": _TIME, "updated_at": _TIME,
        "url": {"type": "string"}, "export_url": {"type": "string"},
        "studio_url": {"type": "string", "description": "The studio page of the project "
                       "(/p/{id})."}}
    painting = {"type": "object", "required": ["id", "status", "url", "png_url"],
                "properties": {"id": ID, "status": {"type": "string"},
                               "created_at": _TIME, "url": {"type": "string"},
                               "png_url": {"type": "string"}}}
    return {
        "ProjectFile": {k: v for k, v in PROJECT_SCHEMA.items() if k not in ("$schema", "$id")}
        | {"description": "A project as one file (GET .../export, POST "
                          "/api/v1/projects/import, painterly paint --project); the same "
                          "schema as GET /api/v1/projects/schema.json."},
        "ProjectDocument": document,
        "ProjectSummary": {"type": "object", "required": list(summary_props),
                           "properties": summary_props},
        "Project": {"type": "object", "required": [*summary_props, "document", "paintings"],
                    "properties": {**summary_props, "document": ref("ProjectDocument"),
                                   "paintings": {"type": "array", "items": painting,
                                                 "description": "The paintings the "
                                                 "document lists that still exist."}}},
        "ProjectList": {"type": "object", "required": ["projects"],
                        "properties": {"projects": {"type": "array",
                                                    "items": ref("ProjectSummary")}}},
        "ProjectRequest": {"type": "object", "required": ["image_id"],
                           "additionalProperties": False,
                           "properties": {"image_id": ID,
                                          "name": {"type": "string", "minLength": 1,
                                                   "maxLength": 200},
                                          "document": ref("ProjectDocument")}},
        "ProjectPatch": {"type": "object", "additionalProperties": False,
                         "properties": {"name": {"type": "string", "minLength": 1,
                                                 "maxLength": 200},
                                        "document": ref("ProjectDocument"),
                                        "job_id": {"type": ["string", "null"]},
                                        "revision": {"type": "integer", "description":
                                                     "Save only if the project is still at "
                                                     "this revision (else 409)."}}},
        "DuplicateRequest": {"type": "object", "additionalProperties": False,
                             "properties": {"name": {"type": "string", "minLength": 1}}},
    }


def paths():
    pid = id_param("project_id", "Project id.")
    tags = ["projects"]
    return {
        "/api/v1/projects": {
            "get": {"operationId": "listProjects", "tags": tags,
                    "summary": "The owner's projects, the latest saved first.",
                    "responses": {**ok("The projects.", ref("ProjectList")), **errors()}},
            "post": {"operationId": "createProject", "tags": tags,
                     "summary": "A new project of an uploaded photo.",
                     "requestBody": {"required": True,
                                     "content": json_content(ref("ProjectRequest"))},
                     "responses": {**ok("The project.", ref("Project"), 201, LOCATION),
                                   **errors(400, 404, 413, 415, 422)}}},
        "/api/v1/projects/import": {"post": {
            "operationId": "importProject", "tags": tags,
            "summary": "Store a project file (its photo and regions too) as a new project.",
            "requestBody": {"required": True, "content": json_content(ref("ProjectFile"))},
            "responses": {**ok("The imported project.", ref("Project"), 201, LOCATION),
                          **errors(400, 413, 415, 422)}}},
        "/api/v1/projects/schema.json": {"get": {
            "operationId": "getProjectSchema", "tags": tags, "security": [],
            "summary": "The project file format as JSON Schema.",
            "responses": ok("JSON Schema (draft 2020-12).", {"type": "object"})}},
        "/api/v1/projects/{project_id}": {
            "get": {"operationId": "getProject", "tags": tags, "parameters": [pid],
                    "responses": {**ok("The project.", ref("Project")), **errors(404)}},
            "patch": {"operationId": "saveProject", "tags": tags, "parameters": [pid],
                      "summary": "Save the name, the document and/or the running job.",
                      "requestBody": {"required": True,
                                      "content": json_content(ref("ProjectPatch"))},
                      "responses": {**ok("The saved project.", ref("Project")),
                                    **errors(400, 404, 409, 413, 415, 422, texts={
                                        **_texts(), 409: "stale_revision: saved since."})}},
            "delete": {"operationId": "deleteProject", "tags": tags, "parameters": [pid],
                       "summary": "Delete the project with what only it uses (its photo, "
                                  "regions and paintings).",
                       "responses": {"204": {"description": "Deleted."}, **errors(404)}}},
        "/api/v1/projects/{project_id}/duplicate": {"post": {
            "operationId": "duplicateProject", "tags": tags, "parameters": [pid],
            "requestBody": {"required": False,
                            "content": json_content(ref("DuplicateRequest"))},
            "responses": {**ok("The copy.", ref("Project"), 201, LOCATION),
                          **errors(400, 404, 422)}}},
        "/api/v1/projects/{project_id}/export": {"get": {
            "operationId": "exportProject", "tags": tags, "parameters": [pid],
            "summary": "The project as one JSON file (photo and labels in base64).",
            "responses": {**ok("The project file (Content-Disposition: attachment).",
                               ref("ProjectFile")), **errors(404)}}},
    }


def _texts():
    from ..schema import ERROR_TEXT

    return dict(ERROR_TEXT)
