"""Per-owner quotas (429 + Retry-After + JSON), DELETE of every resource with its
blobs, and retention (``painterly gc``) (issue 18, part 4)."""

from __future__ import annotations

import datetime as dt
import json
import os

import pytest
from serverkit import assert_json_error, start_painting, upload, upload_ok


def _count(app, model, *where):
    from sqlalchemy import func, select

    from server.db import database

    with database(app).session() as session:
        return session.scalar(select(func.count()).select_from(model).where(*where))


def _blob_ids(app):
    from sqlalchemy import select

    from server.db import database
    from server.models import Blob

    with database(app).session() as session:
        return set(session.scalars(select(Blob.id).where(Blob.cache_key.is_(None))))


def _paint_now(app, job_id):
    from server.paintings.worker import Outcome, run_job

    with app.app_context():
        assert run_job(job_id, hostname="test") == Outcome.DONE


def _quota_error(response, code):
    error = assert_json_error(response, 429, code)
    assert int(response.headers["Retry-After"]) > 0
    return error


# --------------------------------------------------------------- quotas
def test_active_jobs_per_owner_are_capped(make_app, astronaut_png):
    from server.models import Job

    app = make_app(MAX_ACTIVE_JOBS=3, QUOTA_RETRY_AFTER=17)
    heavy = app.test_client()
    image = upload_ok(heavy, astronaut_png)
    jobs = [start_painting(heavy, image["id"], max_size=16) for _ in range(3)]
    response = heavy.post("/api/v1/paintings", json={"image_id": image["id"]})
    error = _quota_error(response, "too_many_jobs")
    assert response.headers["Retry-After"] == "17" and "limit is 3" in error["message"]
    # Another owner is not held back by the first one's backlog.
    light = app.test_client()
    start_painting(light, upload_ok(light, astronaut_png)["id"], max_size=16)
    # A finished (here: cancelled) job frees its place.
    assert heavy.delete(jobs[0]["links"]["self"]).status_code == 202
    start_painting(heavy, image["id"], max_size=16)
    assert _count(app, Job) == 5


def test_candidate_renders_per_owner_are_capped(make_app, astronaut_png):
    app = make_app(MAX_ACTIVE_RENDERS=12, EVOLVE_POPULATION=60)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    first = client.post("/api/v1/evolutions", json={"image_id": image["id"]})
    assert first.status_code == 201
    _quota_error(client.post("/api/v1/evolutions", json={"image_id": image["id"]}),
                 "too_many_renders")
    evo = first.get_json()
    _quota_error(client.post(f"/api/v1/evolutions/{evo['id']}/ratings", json={
        "candidate_id": evo["candidates"][0]["id"], "score": 0.5}), "too_many_renders")


def test_storage_per_owner_is_capped_and_deleting_frees_it(make_app, astronaut_png):
    from server.models import Image

    app = make_app(MAX_STORAGE_BYTES=int(len(astronaut_png) * 1.5))
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    error = _quota_error(upload(client, astronaut_png), "storage_quota")
    assert "DELETE" in error["message"]
    assert _count(app, Image) == 1
    assert client.delete(image["url"]).status_code == 204
    upload_ok(client, astronaut_png)
    upload_ok(app.test_client(), astronaut_png)          # another owner's own quota


# --------------------------------------------------------------- DELETE
def test_deleting_an_image_deletes_all_made_of_it_with_the_blobs(make_app, astronaut_png):
    from server.models import (
        Evolution,
        EvolutionCandidate,
        Image,
        Job,
        Result,
        Segmentation,
    )

    app = make_app(EVOLVE_POPULATION=60)
    other = app.test_client()
    kept = upload_ok(other, astronaut_png)
    kept_job = start_painting(other, kept["id"], max_size=16)
    _paint_now(app, kept_job["id"])
    before = _blob_ids(app)

    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    seg = client.post(f"/api/v1/images/{image['id']}/segmentations",
                      json={"method": "slic", "granularity": 0.3}).get_json()
    done = start_painting(client, image["id"], max_size=16,
                          regions={"segmentation_id": seg["id"], "styles": {"0": {}}})
    _paint_now(app, done["id"])
    assert client.get(done["links"]["svg"]).status_code == 200          # derived, stored
    queued = start_painting(client, image["id"], max_size=16)
    evo = client.post("/api/v1/evolutions", json={"image_id": image["id"]}).get_json()
    assert len(_blob_ids(app) - before) >= 5

    assert client.delete(image["url"]).status_code == 204
    assert _blob_ids(app) == before                   # every blob of it is gone
    for model, where in ((Image, Image.id == image["id"]), (Job, Job.image_id == image["id"]),
                         (Segmentation, Segmentation.image_id == image["id"]),
                         (Evolution, Evolution.id == evo["id"]),
                         (EvolutionCandidate, EvolutionCandidate.evolution_id == evo["id"]),
                         (Result, Result.job_id == done["id"])):
        assert _count(app, model, where) == 0, model
    for path in (image["url"], done["links"]["self"], queued["links"]["self"], seg["url"],
                 f"/api/v1/evolutions/{evo['id']}"):
        assert_json_error(client.get(path), 404, "not_found")
    assert_json_error(client.delete(image["url"]), 404, "not_found")
    # The other owner's image and painting are untouched, and not deletable by this one.
    assert_json_error(client.delete(kept["url"]), 404, "not_found")
    assert other.get(kept_job["links"]["png"]).status_code == 200


def test_deleting_an_evolution_and_a_segmentation(make_app, astronaut_png):
    from server.evolutions.render import render_candidate
    from server.models import EvolutionCandidate, Segmentation

    app = make_app(EVOLVE_POPULATION=60, EVOLVE_PREVIEW_SIZE=32)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    evo = client.post("/api/v1/evolutions", json={"image_id": image["id"]}).get_json()
    with app.app_context():
        render_candidate(evo["candidates"][0]["id"])
    before = _blob_ids(app)
    assert client.delete(f"/api/v1/evolutions/{evo['id']}").status_code == 204
    assert len(before - _blob_ids(app)) == 1          # the rendered preview
    assert _count(app, EvolutionCandidate) == 0
    assert_json_error(client.get(f"/api/v1/evolutions/{evo['id']}"), 404)

    seg = client.post(f"/api/v1/images/{image['id']}/segmentations",
                      json={"method": "slic", "granularity": 0.3}).get_json()
    used = client.post(f"/api/v1/images/{image['id']}/segmentations",
                       json={"method": "slic", "granularity": 0.6}).get_json()
    painting = start_painting(client, image["id"], max_size=16,
                              regions={"segmentation_id": used["id"], "styles": {"0": {}}})
    before = _blob_ids(app)
    assert client.delete(seg["url"]).status_code == 204
    after_seg = _blob_ids(app)
    assert len(before - after_seg) == 1
    # The labels a painting paints with are kept while the painting needs them.
    assert client.delete(used["url"]).status_code == 204
    assert _blob_ids(app) == after_seg
    assert _count(app, Segmentation) == 0
    _paint_now(app, painting["id"])
    assert client.get(painting["links"]["png"]).status_code == 200
    assert_json_error(client.delete(seg["url"]), 404)


# ------------------------------------------------------------ retention
def test_gc_deletes_expired_anonymous_owners_and_orphan_blobs(make_app, astronaut_png, capsys):
    from server import cli
    from server.db import database, store_blob
    from server.models import Image, Owner, utcnow
    from server.storage import collect_garbage

    app = make_app(ANONYMOUS_RETENTION_DAYS=30)
    anonymous, programmer = app.test_client(), app.test_client()
    upload_ok(anonymous, astronaut_png)
    token = programmer.post("/api/v1/tokens").get_json()["token"]
    upload_ok(programmer, astronaut_png, headers={"Authorization": f"Bearer {token}"})
    with database(app).session() as session:
        orphan = store_blob(session, b"left behind", kind="upload", media_type="image/png")
        session.commit()
    assert _count(app, Owner) == 2

    # Recent activity: nothing expires; the orphan is younger than its grace.
    assert cli.main(["gc", "--instance", app.instance_path]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["owners"] == 0 and report["orphan_blobs"] == 0

    stray = os.path.join(app.instance_path, "blobs", "ab", "stray")  # a file no row names
    os.makedirs(os.path.dirname(stray), exist_ok=True)
    with open(stray, "wb") as fh:
        fh.write(b"x" * 10)
    later = utcnow() + dt.timedelta(days=31)
    with app.app_context():
        from server.db import get_db

        dry = collect_garbage(get_db(), retention_days=30, now=later, dry_run=True)
        assert len(dry["owners"]) == 1 and dry["orphan_blobs"] == 1
        assert dry["orphan_files"] == 1 and os.path.exists(stray)
        assert _count(app, Owner) == 2
        done = collect_garbage(get_db(), retention_days=30, now=later)
    assert done["bytes_freed"] >= len(b"left behind")
    assert _count(app, Owner) == 1 and _count(app, Image) == 1      # the token owner's
    assert orphan.id not in _blob_ids(app)
    assert done["orphan_files"] == 1 and not os.path.exists(stray)
    assert programmer.get("/api/v1/paintings",
                          headers={"Authorization": f"Bearer {token}"}).status_code == 200
    assert cli.main(["gc", "--instance", app.instance_path, "--retention-days", "0"]) == 2


@pytest.mark.parametrize("path", ["/api/v1/images/{}", "/api/v1/evolutions/{}",
                                  "/api/v1/images/{}/segmentations/{}"])
def test_deletes_of_unknown_ids_are_404(bare_client, path):
    assert_json_error(bare_client.delete(path.format("0" * 32, "1" * 32)), 404, "not_found")


def test_a_finish_over_the_job_quota_leaves_the_evolution_open(make_app, astronaut_png):
    app = make_app(MAX_ACTIVE_JOBS=1, EVOLVE_POPULATION=60)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    start_painting(client, image["id"], max_size=16)             # the owner's one job
    evo = client.post("/api/v1/evolutions", json={"image_id": image["id"]}).get_json()
    _quota_error(client.post(f"/api/v1/evolutions/{evo['id']}/finish"), "too_many_jobs")
    assert client.get(f"/api/v1/evolutions/{evo['id']}").get_json()["painting_id"] is None
    rated = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                        json={"candidate_id": evo["candidates"][0]["id"], "score": 0.5})
    assert rated.status_code == 200


def test_a_token_can_be_revoked(bare_client):
    token = bare_client.post("/api/v1/tokens").get_json()["token"]
    auth = {"Authorization": f"Bearer {token}"}
    assert bare_client.get("/api/v1/paintings", headers=auth).status_code == 200
    assert bare_client.delete("/api/v1/tokens/current", headers=auth).status_code == 204
    assert_json_error(bare_client.get("/api/v1/paintings", headers=auth), 401, "unauthorized")
    assert_json_error(bare_client.delete("/api/v1/tokens/current", headers=auth), 401)
    assert_json_error(bare_client.delete("/api/v1/tokens/current"), 400, "invalid_request")
