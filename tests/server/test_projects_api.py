"""Studio projects through the HTTP API (issue 16): CRUD, ownership, export / import
round trip, bad files, deletion with the photo's blobs, and the painting a project
makes (server.projects, painter.project)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image
from serverkit import assert_json_error, start_painting, upload_ok, wait_for

SHAPE = (61, 83)          # (H, W): odd and not square


@pytest.fixture
def photo(client, photo_png_at):
    return upload_ok(client, photo_png_at(SHAPE))


def _regions(client, image_id):
    width = SHAPE[1]
    response = client.post(f"/api/v1/images/{image_id}/segmentations", json={"shapes": [
        {"type": "polygon", "points": [[2, 2], [width // 2, 2], [width // 2, 40], [2, 40]],
         "name": "Sky"}]})
    assert response.status_code == 201, response.get_data(as_text=True)
    return response.get_json()


def _document(seg=None):
    doc = {"painter": "layered", "preset": "impressionist", "params": {"stroke_size": 12},
           "options": {"seed": 5, "max_size": 83, "ordering": "rgb-min", "lighting": False},
           "elements": [{"kind": "regular", "x": 30, "y": 20, "rotation": 30, "radius": 12,
                         "strength": 1}]}
    if seg is not None:
        doc["regions"] = {"segmentation_id": seg["id"], "mode": "shapes",
                          "shapes": [{"type": "polygon", "points": [[2, 2], [41, 2], [41, 40],
                                                                    [2, 40]], "name": "Sky"}],
                          "regions": [{"id": r["id"], "name": r["name"], "color": r["color"]}
                                      for r in seg["regions"]],
                          "styles": {"1": {"preset": "pointillist", "params": {"opacity": 0.8}}}}
    return doc


def _create(client, photo, **body):
    response = client.post("/api/v1/projects", json={"image_id": photo["id"], **body})
    assert response.status_code == 201, response.get_data(as_text=True)
    project = response.get_json()
    assert response.headers["Location"].endswith(project["url"])
    return project


def test_create_list_get_rename_save(client, photo):
    seg = _regions(client, photo["id"])
    project = _create(client, photo, name="  Beach  ", document=_document(seg))
    assert project["name"] == "Beach" and project["image_id"] == photo["id"]
    assert project["studio_url"] == f"/p/{project['id']}"
    assert project["document"]["regions"]["styles"]["1"]["preset"] == "pointillist"
    assert project["document"]["photo"] == {"width": SHAPE[1], "height": SHAPE[0]}
    listed = client.get("/api/v1/projects").get_json()["projects"]
    assert [p["id"] for p in listed] == [project["id"]]
    assert listed[0]["thumbnail_url"] == photo["content_url"]
    assert "document" not in listed[0]

    renamed = client.patch(project["url"], json={"name": "Harbour"}).get_json()
    assert renamed["name"] == "Harbour" and renamed["revision"] == 1
    doc = _document(seg)
    doc["params"] = {"stroke_size": 20}
    saved = client.patch(project["url"], json={"document": doc, "revision": 1}).get_json()
    assert saved["revision"] == 2 and saved["document"]["params"] == {"stroke_size": 20}
    assert saved["name"] == "Harbour" and saved["document"]["name"] == "Harbour"
    # A save against an older revision (another tab) is refused.
    assert_json_error(client.patch(project["url"], json={"document": doc, "revision": 1}),
                      409, "stale_revision")
    again = client.get(project["url"]).get_json()
    assert again["document"]["params"] == {"stroke_size": 20}

    # A second project is listed first (the latest saved).
    other = _create(client, photo, name="Second")
    assert [p["id"] for p in client.get("/api/v1/projects").get_json()["projects"]] == \
        [other["id"], project["id"]]


def test_another_owner_gets_404(app, client, photo):
    project = _create(client, photo, name="Mine")
    stranger = app.test_client()
    for method, path, body in (("get", project["url"], None),
                               ("patch", project["url"], {"name": "Theirs"}),
                               ("delete", project["url"], None),
                               ("post", project["url"] + "/duplicate", {}),
                               ("get", project["export_url"], None)):
        response = getattr(stranger, method)(path, json=body) if body is not None else \
            getattr(stranger, method)(path)
        assert_json_error(response, 404, "not_found")
    assert stranger.get("/api/v1/projects").get_json()["projects"] == []
    # Nor can a project be made of another owner's photo or segmentation.
    assert_json_error(stranger.post("/api/v1/projects", json={"image_id": photo["id"]}),
                      404, "not_found", "image_id")
    assert client.get(project["url"]).get_json()["name"] == "Mine"


def test_bad_documents_are_4xx_json(client, photo):
    url = "/api/v1/projects"
    assert_json_error(client.post(url, data="{nope", content_type="application/json"),
                      400, "invalid_json")
    assert_json_error(client.post(url, json={"name": "x"}), 400, field="image_id")
    assert_json_error(client.post(url, json={"image_id": photo["id"], "name": ""}), 422,
                      field="name")
    assert_json_error(client.post(url, json={"image_id": photo["id"],
                                             "document": {"version": 99}}),
                      400, "invalid_project", "document.version")
    assert_json_error(client.post(url, json={"image_id": photo["id"],
                                             "document": {"params": {"a": [1]}}}),
                      400, "invalid_project", "document.params.a")
    assert_json_error(client.post(url, json={"image_id": photo["id"],
                                             "document": {"options": {"max_size": 5}}}),
                      400, "invalid_project", "document.options.max_size")
    assert_json_error(client.post(url, json={"image_id": photo["id"], "document": {
        "regions": {"segmentation_id": "0" * 32}}}), 404, "not_found",
        "document.regions.segmentation_id")
    project = _create(client, photo)
    assert_json_error(client.patch(project["url"], json={"colour": 1}), 400, field="colour")
    # Import: not a project, a newer version, a photo that is not an image.
    imp = "/api/v1/projects/import"
    assert_json_error(client.post(imp, json={"format": "something"}), 400, "invalid_project",
                      "format")
    assert_json_error(client.post(imp, json={"format": "painterly.project", "version": 2}),
                      400, "invalid_project", "version")
    assert_json_error(client.post(imp, json={"format": "painterly.project", "version": 1}),
                      400, "invalid_project", "photo.data")
    assert_json_error(client.post(imp, json={"format": "painterly.project", "version": 1,
                                             "photo": {"data": "!!!"}}),
                      400, "invalid_project", "photo.data")
    assert_json_error(client.post(imp, json={"format": "painterly.project", "version": 1,
                                             "photo": {"data": "aGVsbG8="}}),
                      415, field="photo.data")


def _labels(data):
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im).astype(np.int64)


def test_export_import_round_trip(client, photo, app):
    seg = _regions(client, photo["id"])
    project = _create(client, photo, name="Round trip", document=_document(seg))
    response = client.get(project["export_url"])
    assert response.status_code == 200
    assert 'filename="Round-trip.painterly.json"' in response.headers["Content-Disposition"]
    exported = response.get_json()
    assert exported["format"] == "painterly.project" and exported["version"] == 1
    assert exported["photo"]["width"] == SHAPE[1] and "segmentation_id" not in exported["regions"]
    assert exported["regions"]["labels"]

    # Another owner imports the file: a photo, a segmentation and a project of its own.
    other = app.test_client()
    response = other.post("/api/v1/projects/import", json=exported)
    assert response.status_code == 201, response.get_data(as_text=True)
    imported = response.get_json()
    assert imported["name"] == "Round trip" and imported["image_id"] != photo["id"]
    doc = imported["document"]
    for key in ("painter", "preset", "params", "options", "elements"):
        assert doc[key] == project["document"][key], key
    assert doc["regions"]["styles"] == project["document"]["regions"]["styles"]
    assert doc["regions"]["shapes"] == project["document"]["regions"]["shapes"]
    new_seg = doc["regions"]["segmentation_id"]
    assert new_seg and new_seg != seg["id"]
    mine = client.get(seg["labels_url"]).data
    theirs = other.get(f"/api/v1/images/{imported['image_id']}/segmentations/{new_seg}"
                       "/labels.png")
    assert theirs.status_code == 200
    assert np.array_equal(_labels(mine), _labels(theirs.data))
    assert np.array_equal(
        np.asarray(Image.open(io.BytesIO(client.get(photo["content_url"]).data))),
        np.asarray(Image.open(io.BytesIO(other.get(
            f"/api/v1/images/{imported['image_id']}/content").data))))
    # Exporting the import gives the same file again (but the paintings' records).
    again = other.get(imported["export_url"]).get_json()
    for key in ("painter", "preset", "params", "options", "elements", "photo"):
        assert again[key] == exported[key], key
    assert again["regions"]["labels"] and again["regions"]["styles"] == \
        exported["regions"]["styles"]


def test_painting_history_duplicate_and_delete(client, photo):
    seg = _regions(client, photo["id"])
    project = _create(client, photo, name="Paint", document=_document(seg))
    job = start_painting(client, photo["id"], preset="impressionist", max_size=40, seed=1)
    doc = {**project["document"], "paintings": [{"id": job["id"]}]}
    saved = client.patch(project["url"], json={"document": doc, "job_id": job["id"]}).get_json()
    assert saved["job_id"] == job["id"]
    wait_for(client, job["id"], {"done"}, timeout=300)   # the first painting may compile kernels
    got = client.get(project["url"]).get_json()
    assert [p["id"] for p in got["paintings"]] == [job["id"]]
    assert got["thumbnail_url"].endswith(f"/paintings/{job['id']}/painting.png")
    exported = client.get(project["export_url"]).get_json()
    assert exported["paintings"][0]["params"]["stroke_size"] > 0
    assert exported["paintings"][0]["status"] == "done"

    twin = client.post(project["url"] + "/duplicate", json={}).get_json()
    assert twin["name"] == "Paint (copy)" and twin["image_id"] == photo["id"]
    assert twin["document"]["regions"]["segmentation_id"] != seg["id"]
    # Deleting the copy keeps the photo, the painting and the original's regions.
    assert client.delete(twin["url"]).status_code == 204
    assert_json_error(client.get(twin["url"]), 404)
    assert client.get(photo["url"]).status_code == 200
    assert client.get(f"/api/v1/paintings/{job['id']}").status_code == 200
    assert client.get(seg["url"]).status_code == 200
    assert_json_error(client.get(
        f"/api/v1/images/{photo['id']}/segmentations/"
        f"{twin['document']['regions']['segmentation_id']}"), 404)
    # Deleting the last project of the photo deletes the photo with its paintings.
    assert client.delete(project["url"]).status_code == 204
    assert_json_error(client.get(photo["url"]), 404)
    assert_json_error(client.get(f"/api/v1/paintings/{job['id']}"), 404)
    assert client.get("/api/v1/projects").get_json()["projects"] == []


def test_schema_is_served_and_in_openapi(client):
    schema = client.get("/api/v1/projects/schema.json").get_json()
    assert schema["properties"]["format"] == {"const": "painterly.project"}
    doc = client.get("/api/v1/openapi.json").get_json()
    assert "ProjectFile" in doc["components"]["schemas"]
    assert {"get", "post"} <= set(doc["paths"]["/api/v1/projects"])
    assert {"get", "patch", "delete"} <= set(doc["paths"]["/api/v1/projects/{project_id}"])


def test_storage_quota_applies_to_import(make_app, photo_png_at):
    from painter.project import encode_base64

    app = make_app(MAX_STORAGE_BYTES=1000)
    client = app.test_client()
    body = {"format": "painterly.project", "version": 1,
            "photo": {"data": encode_base64(photo_png_at(SHAPE))}}
    assert_json_error(client.post("/api/v1/projects/import", json=body), 429, "storage_quota")


def test_a_database_from_before_projects_gets_the_table(make_app, photo_png_at):
    import sqlalchemy as sa

    from server.db import database

    first = make_app()
    with database(first).engine.begin() as conn:
        conn.exec_driver_sql("DROP TABLE projects")
    database(first).dispose()
    app = make_app()                                  # starting again upgrades the database
    assert "projects" in sa.inspect(database(app).engine).get_table_names()
    client = app.test_client()
    photo = upload_ok(client, photo_png_at(SHAPE))
    assert client.post("/api/v1/projects", json={"image_id": photo["id"]}).status_code == 201


def test_retention_counts_project_saves_and_deletes_projects_with_their_owner(bare_app,
                                                                             photo_png_at):
    import datetime as dt

    from server.db import get_db
    from server.models import Owner, Project
    from server.storage import collect_garbage

    client = bare_app.test_client()
    photo = upload_ok(client, photo_png_at(SHAPE))
    project = _create(client, photo, name="Kept while edited")
    later = dt.datetime.now(dt.UTC) + dt.timedelta(days=40)
    with bare_app.app_context():
        db = get_db()
        row = db.get(Project, project["id"])
        owner_id = row.owner_id
        row.updated_at = later - dt.timedelta(days=2)        # saved recently, seen from `later`
        db.commit()
        collect_garbage(db, retention_days=30, now=later)
        assert db.get(Project, project["id"]) is not None
        db.get(Project, project["id"]).updated_at = later - dt.timedelta(days=35)
        db.commit()
        collect_garbage(db, retention_days=30, now=later)
        db.expire_all()
        assert db.get(Project, project["id"]) is None and db.get(Owner, owner_id) is None


def test_documents_with_nan_or_blank_region_names_are_400(client, photo):
    url = "/api/v1/projects"
    body = '{"image_id": "IMAGE", "document": {"elements": [{"x": NaN}]}}'
    response = client.post(url, data=body.replace("IMAGE", photo["id"]),
                           content_type="application/json")
    assert_json_error(response, 400, field="document")
    assert_json_error(client.post(url, json={"image_id": photo["id"], "document": {
        "regions": {"regions": [{"id": 0, "name": " "}]}}}), 400, "invalid_project",
        "document.regions.regions[0].name")
