"""A database of an older version is brought up to the models when an app starts:
the columns added since appear, the old rows still serve and paint, and starting
again changes nothing (SQLite and PostgreSQL)."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest
import sqlalchemy as sa
from serverkit import assert_json_error, upload_ok

#: The columns of ``jobs`` that versions before the painter registry lack.
NEW_JOB_COLUMNS = ("painter", "params")
OLD_SEGMENTATION = {"colour_jitter": 0.3, "max_bend": 0.2, "turbulence": 0.75, "pleasure": 0.8,
                    "arousal": 0.4, "jaggedness": 1.0, "undulation": 0.5, "dampening": 0.25}

pytestmark = pytest.mark.parametrize("backend", ["embedded", "postgres"], indirect=True)


def _columns(app, table="jobs"):
    from server.db import database

    return {c["name"] for c in sa.inspect(database(app).engine).get_columns(table)}


def _make_old(app, owner_id, image_id):
    """Turn the app's database into what the version before the registry left: no
    ``painter``/``params`` columns, and two queued jobs as that version wrote them
    (a layered painting, and one finished from a segmentation evolution)."""
    from painter.style import Style, get_preset
    from server.db import database, new_id

    engine = database(app).engine
    now = dt.datetime.now(dt.timezone.utc).replace(tzinfo=None)
    common = dict(owner_id=owner_id, image_id=image_id, status="queued", progress=0.0,
                  created_at=now, queued_at=now, attempts=0, seed=11, max_size=80,
                  ordering="random", lighting=True)
    layered = dict(common, id=new_id(), preset="van-gogh",
                   style=get_preset("van-gogh").style.to_dict(), segmentation=None)
    segmented = dict(common, id=new_id(), preset="segmentation", style=Style().to_dict(),
                     segmentation=OLD_SEGMENTATION)
    with engine.begin() as conn:
        for column in NEW_JOB_COLUMNS:
            conn.exec_driver_sql(f"ALTER TABLE jobs DROP COLUMN {column}")
        jobs = sa.Table("jobs", sa.MetaData(), autoload_with=conn)
        conn.execute(jobs.insert(), [layered, segmented])
    database(app).dispose()
    return layered["id"], segmented["id"]


def test_an_old_database_is_upgraded_at_startup(make_app, astronaut_png):
    from painter.imageio import load_image, resize_to_max
    from painter.painters.registry import paint_with
    from server.db import database, upgrade_schema
    from server.models import Image
    from server.paintings.worker import Outcome, run_job

    first = make_app()
    client = first.test_client(use_cookies=False)
    token = client.post("/api/v1/tokens").get_json()["token"]
    headers = {"Authorization": f"Bearer {token}"}
    image = upload_ok(client, astronaut_png, headers=headers)
    with database(first).session() as session:
        owner_id = session.get(Image, image["id"]).owner_id
    layered_id, segmented_id = _make_old(first, owner_id, image["id"])
    assert not set(NEW_JOB_COLUMNS) & _columns(first)

    app = make_app()                      # starting on the old database upgrades it
    assert set(NEW_JOB_COLUMNS) <= _columns(app)
    assert upgrade_schema(database(app).engine) == []
    client = app.test_client(use_cookies=False)

    old = client.get(f"/api/v1/paintings/{segmented_id}", headers=headers).get_json()
    assert old["parameters"]["painter"] == "segmentation"
    assert old["parameters"]["params"] == OLD_SEGMENTATION
    assert old["parameters"]["preset"] is None and old["parameters"]["style"] is None
    old = client.get(f"/api/v1/paintings/{layered_id}", headers=headers).get_json()
    assert old["parameters"]["painter"] == "layered"
    assert old["parameters"]["preset"] == "van-gogh"
    assert old["parameters"]["params"] == old["parameters"]["style"]
    # A segmentation painting has no style map; a layered one still does.
    assert_json_error(client.get(f"/api/v1/paintings/{segmented_id}/style-map?param=opacity",
                                 headers=headers), 404, "not_found")

    # The old rows still paint, each with its own painter and parameters.
    with app.app_context():
        assert run_job(layered_id) == Outcome.DONE
        assert run_job(segmented_id) == Outcome.DONE
    photo = load_image(client.get(image["content_url"], headers=headers).data)
    expected = paint_with("segmentation", resize_to_max(photo, 80), OLD_SEGMENTATION, seed=11)
    done = client.get(f"/api/v1/paintings/{segmented_id}", headers=headers).get_json()
    assert done["status"] == "done", done
    png = client.get(done["links"]["png"], headers=headers).data
    assert np.array_equal(load_image(png), load_image(expected.to_png()))
    done = client.get(f"/api/v1/paintings/{layered_id}", headers=headers).get_json()
    assert done["status"] == "done", done
    assert client.get(f"/api/v1/paintings/{layered_id}/style-map?param=opacity",
                      headers=headers).status_code == 200

    # New jobs on the upgraded database record their painter and parameters.
    response = client.post("/api/v1/paintings", headers=headers, json={
        "image_id": image["id"], "painter": "segmentation", "params": {"pleasure": 0.1}})
    assert response.status_code == 202, response.get_data(as_text=True)
    job_id = response.get_json()["id"]
    with app.app_context():
        assert run_job(job_id) == Outcome.DONE
    new = client.get(f"/api/v1/paintings/{job_id}", headers=headers).get_json()
    assert new["status"] == "done" and new["parameters"]["params"]["pleasure"] == 0.1

    again = make_app()                    # and starting once more changes nothing
    assert _columns(again) == _columns(app)
    assert again.test_client(use_cookies=False).get(
        f"/api/v1/paintings/{job_id}", headers=headers).get_json() == new


def test_a_column_no_old_row_could_fill_is_refused(make_app):
    from server.db import database, upgrade_schema

    engine = database(make_app()).engine
    old = sa.MetaData()
    sa.Table("upgrade_probe", old, sa.Column("id", sa.Integer, primary_key=True))
    old.create_all(engine)
    new = sa.MetaData()
    sa.Table("upgrade_probe", new, sa.Column("id", sa.Integer, primary_key=True),
             sa.Column("note", sa.String(20), server_default="none", nullable=False),
             sa.Column("extra", sa.Integer))
    assert sorted(upgrade_schema(engine, new)) == ["upgrade_probe.extra", "upgrade_probe.note"]
    assert upgrade_schema(engine, new) == []
    sa.Table("upgrade_probe", new, sa.Column("must", sa.Integer, nullable=False),
             extend_existing=True)
    with pytest.raises(RuntimeError, match="upgrade_probe.must"):
        upgrade_schema(engine, new)
