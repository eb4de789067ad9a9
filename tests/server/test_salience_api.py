"""The salience feature over HTTP: overlays, classifier models (per owner), salience
paintings naming a model, and the genetic search with its per-generation fitness,
best painting so far, shared evaluations and resumption after a killed worker."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from PIL import Image
from serverkit import assert_json_error, png_bytes, upload_ok, wait_for


def _squares(size=64):
    """A photo of two flat squares on a flat ground, and its label mask: 2 (class
    'edge') on the squares' outlines, 1 (not salient) on the flat insides and ground."""
    img = np.full((size, size, 3), 40, np.uint8)
    img[12:30, 10:30] = (220, 200, 60)
    img[36:56, 34:58] = (60, 120, 230)
    mask = np.ones((size, size), np.uint8)
    for r0, r1, c0, c1 in ((12, 30, 10, 30), (36, 56, 34, 58)):
        mask[r0 - 1:r0 + 2, c0 - 1:c1 + 1] = 2
        mask[r1 - 2:r1 + 1, c0 - 1:c1 + 1] = 2
        mask[r0 - 1:r1 + 1, c0 - 1:c0 + 2] = 2
        mask[r0 - 1:r1 + 1, c1 - 2:c1 + 1] = 2
    return img, mask


def _mask_b64(mask, mode="L"):
    buf = io.BytesIO()
    if mode == "RGBA":
        rgba = np.zeros(mask.shape + (4,), np.uint8)
        rgba[..., 0] = mask
        rgba[..., 3] = np.where(mask > 0, 255, 0)
        Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
        return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
    Image.fromarray(mask, "L").save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


@pytest.fixture(scope="module")
def squares():
    img, mask = _squares()
    return png_bytes(img), mask


def _train(client, image_id, mask, name="edges", classes=("edge",), mode="L"):
    return client.post("/api/v1/salience/models", json={
        "name": name, "classes": list(classes),
        "examples": [{"image_id": image_id, "mask": _mask_b64(mask, mode)}]})


# ------------------------------------------------------------------ models
def test_models_create_list_get_delete(client, squares):
    png, mask = squares
    image = upload_ok(client, png)
    listed = client.get("/api/v1/salience/models").get_json()["models"]
    assert [m["name"] for m in listed] == ["default"] and listed[0]["builtin"]
    response = _train(client, image["id"], mask, mode="RGBA")
    assert response.status_code == 201, response.get_data(as_text=True)
    model = response.get_json()
    assert model["name"] == "edges" and not model["builtin"]
    assert [c["name"] for c in model["classes"]] == ["edge"]
    assert model["classes"][0]["label"] == 2
    counts = model["examples"][0]["counts"]
    assert counts["2"] == int((mask == 2).sum()) and counts["1"] == int((mask == 1).sum())
    assert response.headers["Location"].endswith(model["id"])
    assert client.get(f"/api/v1/salience/models/{model['id']}").get_json() == model
    names = [m["name"] for m in client.get("/api/v1/salience/models").get_json()["models"]]
    assert names == ["default", "edges"]
    assert_json_error(_train(client, image["id"], mask), 409, "name_taken")
    assert client.delete(f"/api/v1/salience/models/{model['id']}").status_code == 204
    assert client.get(f"/api/v1/salience/models/{model['id']}").status_code == 404
    names = [m["name"] for m in client.get("/api/v1/salience/models").get_json()["models"]]
    assert names == ["default"]


def test_trained_model_marks_the_painted_class(client, squares):
    """The overlay of a model trained on outlines calls the outlines 'edge' and the
    flat insides not salient."""
    png, mask = squares
    image = upload_ok(client, png)
    assert _train(client, image["id"], mask, name="outlines").status_code == 201
    body = client.get(f"/api/v1/images/{image['id']}/salience?model=outlines").get_json()
    assert body["model"] == "outlines" and [c["name"] for c in body["classes"]] == ["edge"]
    classes = np.asarray(Image.open(io.BytesIO(client.get(body["classes_url"]).data)))
    labelled = classes[..., 3] > 0
    assert labelled[mask == 2].mean() > 0.5
    inside = np.zeros_like(mask, bool)
    inside[16:26, 14:26] = True
    assert labelled[inside].mean() < 0.2


def test_models_are_per_owner(app, worker, squares):
    png, mask = squares
    alice, bob = app.test_client(), app.test_client()
    image = upload_ok(alice, png)
    model = _train(alice, image["id"], mask, name="mine").get_json()
    assert bob.get(f"/api/v1/salience/models/{model['id']}").status_code == 404
    assert bob.delete(f"/api/v1/salience/models/{model['id']}").status_code == 404
    assert "mine" not in [m["name"] for m in
                          bob.get("/api/v1/salience/models").get_json()["models"]]
    bob_image = upload_ok(bob, png)
    # Bob can neither paint with Alice's model nor train on Alice's image.
    response = bob.post("/api/v1/paintings", json={"image_id": bob_image["id"],
                                                    "painter": "salience",
                                                    "salience_model": "mine"})
    assert_json_error(response, 422, "invalid_value", "salience_model")
    assert_json_error(_train(bob, image["id"], mask), 404, "not_found", "examples[0].image_id")
    # Bob's own model of the same name is his.
    assert _train(bob, bob_image["id"], mask, name="mine").status_code == 201


@pytest.mark.parametrize("change, status, field", [
    ({"name": ""}, 422, "name"),
    ({"name": 3}, 400, "name"),
    ({"classes": []}, 422, "classes"),
    ({"classes": ["edge", "edge"]}, 422, "classes"),
    ({"classes": ["Edge!"]}, 422, "classes[0]"),
    ({"classes": ["not_salient"]}, 422, "classes[0]"),
    ({"classes": [7]}, 400, "classes[0]"),
    ({"examples": []}, 422, "examples"),
    ({"extra": 1}, 400, "extra"),
])
def test_bad_model_requests_are_4xx(client, squares, change, status, field):
    png, mask = squares
    image = upload_ok(client, png)
    body = {"name": "bad", "classes": ["edge"],
            "examples": [{"image_id": image["id"], "mask": _mask_b64(mask)}], **change}
    assert_json_error(client.post("/api/v1/salience/models", json=body), status, field=field)


def test_bad_masks_are_422(client, squares):
    png, mask = squares
    image = upload_ok(client, png)
    wrong_size = _train(client, image["id"], mask[:40, :50], name="a")
    error = assert_json_error(wrong_size, 422, "invalid_value", "examples[0].mask")
    assert "64 x 64" in error["message"]
    unknown_label = mask.copy()
    unknown_label[0, 0] = 5
    assert_json_error(_train(client, image["id"], unknown_label, name="b"), 422,
                      "invalid_value", "examples[0].mask")
    no_class = np.ones_like(mask)
    error = assert_json_error(_train(client, image["id"], no_class, name="c"), 422,
                              "invalid_value", "examples")
    assert "edge" in error["message"]
    body = {"name": "d", "classes": ["edge"],
            "examples": [{"image_id": image["id"], "mask": "not base64!"}]}
    assert_json_error(client.post("/api/v1/salience/models", json=body), 422,
                      "invalid_value", "examples[0].mask")


# ------------------------------------------------------------------ overlays
def test_overlay_endpoints(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    body = client.get(f"/api/v1/images/{image['id']}/salience").get_json()
    assert body["model"] == "default" and body["model_id"] is None
    assert {c["name"] for c in body["classes"]} >= {"edge"}
    assert (body["width"], body["height"]) == (96, 96)
    assert body["seconds"] is not None
    again = client.get(f"/api/v1/images/{image['id']}/salience").get_json()
    assert again["seconds"] is None                    # kept, not measured again
    heat = client.get(body["map_url"])
    assert heat.status_code == 200 and heat.mimetype == "image/png"
    rgba = np.asarray(Image.open(io.BytesIO(heat.data)))
    assert rgba.shape == (96, 96, 4)
    assert rgba[..., 3].max() == 255 and rgba[..., 3].min() < 64   # alpha is the salience
    classes = np.asarray(Image.open(io.BytesIO(client.get(body["classes_url"]).data)))
    assert classes.shape == (96, 96, 4) and (classes[..., 3] > 0).any()
    assert_json_error(client.get(f"/api/v1/images/{image['id']}/salience?model=nope"), 422,
                      "invalid_value", "model")
    assert client.get(f"/api/v1/images/{'0' * 32}/salience").status_code == 404


# ------------------------------------------------------------------ paintings
def test_one_pass_painting_names_a_stored_model(client, squares):
    png, mask = squares
    image = upload_ok(client, png)
    model = _train(client, image["id"], mask, name="strokes").get_json()
    response = client.post("/api/v1/paintings", json={"image_id": image["id"],
                                                       "painter": "salience",
                                                       "salience_model": "strokes", "seed": 3})
    assert response.status_code == 202, response.get_data(as_text=True)
    done = wait_for(client, response.get_json()["id"])
    assert done["status"] == "done", done
    got = client.get(f"/api/v1/salience/paintings/{done['id']}").get_json()
    assert got["salience"]["model"] == "strokes"
    assert got["salience"]["model_id"] == model["id"]
    assert got["salience"]["generations"] is None
    # Another painter does not take the option; a model nobody trained is a 422.
    assert_json_error(client.post("/api/v1/paintings", json={
        "image_id": image["id"], "painter": "layered", "salience_model": "strokes"}),
        400, field="salience_model")
    assert_json_error(client.post("/api/v1/paintings", json={
        "image_id": image["id"], "painter": "salience", "salience_model": "untrained"}),
        422, "invalid_value", "salience_model")
    # The model paints an active painting: deleting it waits.
    busy = client.post("/api/v1/salience/paintings", json={
        "image_id": image["id"], "salience_model": "strokes", "generations": 200,
        "population": 4, "window": 100}).get_json()
    assert_json_error(client.delete(f"/api/v1/salience/models/{model['id']}"), 409, "in_use")
    client.delete(f"/api/v1/paintings/{busy['id']}")


@pytest.mark.parametrize("change, status, field", [
    ({"generations": 0}, 422, "generations"),
    ({"population": 3}, 422, "population"),
    ({"population": "4"}, 400, "population"),
    ({"tolerance": -1}, 422, "tolerance"),
    ({"salience_model": "unknown"}, 422, "salience_model"),
    ({"painter": "layered"}, 400, "painter"),
    ({"ordering": "random"}, 400, "ordering"),
])
def test_bad_search_requests_are_4xx(client, astronaut_png, change, status, field):
    image = upload_ok(client, astronaut_png)
    body = {"image_id": image["id"], "generations": 2, "population": 4, **change}
    assert_json_error(client.post("/api/v1/salience/paintings", json=body), status,
                      field=field)
    missing = {"image_id": image["id"]}
    assert_json_error(client.post("/api/v1/salience/paintings", json=missing), 400,
                      field="generations")


def _search(client, image_id, **fields):
    body = {"image_id": image_id, "generations": 3, "population": 5, "seed": 7,
            "max_size": 64, **fields}
    response = client.post("/api/v1/salience/paintings", json=body)
    assert response.status_code == 202, response.get_data(as_text=True)
    return response.get_json()


def test_search_reports_each_generation_and_its_best_painting(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    started = _search(client, image["id"])
    assert started["salience"]["generations"] == 3
    assert started["salience"]["fitness_history"] == []
    assert_json_error(client.get(started["salience"]["best_url"]), 409, "not_ready")
    seen = []
    while True:
        body = client.get(f"/api/v1/salience/paintings/{started['id']}").get_json()
        history = body["salience"]["fitness_history"]
        if not seen or len(history) > len(seen[-1]):
            seen.append(history)
            if history:
                best = client.get(body["salience"]["best_url"])
                assert best.status_code == 200 and best.mimetype == "image/png"
        if body["status"] in ("done", "failed", "cancelled"):
            break
    assert body["status"] == "done", body
    history = body["salience"]["fitness_history"]
    assert [h["generation"] for h in history] == [0, 1, 2, 3]
    best = [h["best"] for h in history]
    assert all(b2 >= b1 for b1, b2 in zip(best, best[1:]))      # the elite is kept
    for h in history:
        assert h["worst"] <= h["mean"] <= h["best"] <= 1.0
    assert body["salience"]["generation"] == 3
    assert body["salience"]["best_fitness"] == pytest.approx(max(best))
    assert body["timings"]["evaluations"] == 5 + 3 * 4            # elite of 5 is 1
    png = client.get(body["links"]["png"])
    assert png.status_code == 200
    assert Image.open(io.BytesIO(png.data)).size == (64, 64)


def test_cancelling_a_search_stops_it(client, astronaut_png):
    image = upload_ok(client, astronaut_png)
    started = _search(client, image["id"], generations=500, window=100)
    wait_for(client, started["id"], ("running",),
             predicate=lambda b: b["stage"] and b["stage"].startswith("generation"))
    assert client.delete(f"/api/v1/paintings/{started['id']}").status_code == 202
    body = wait_for(client, started["id"], ("cancelled",))
    got = client.get(f"/api/v1/salience/paintings/{body['id']}").get_json()
    assert got["salience"]["generation"] < 500
    assert client.get(got["salience"]["best_url"]).status_code == 200


def test_evaluation_task_matches_the_engine(bare_app, astronaut_png):
    """A generation's evaluation, done by the task on any worker, gives the fitness and
    edges the engine gives in process (the analysis is rebuilt the same)."""
    from painter.imageio import load_image, resize_to_max
    from painter.painters.salience import (
        Genome,
        SalienceParams,
        analyse,
        evaluate_genome,
        random_genome,
        unpack_edges,
    )
    from server.db import get_db, new_id
    from server.models import Job, SalienceEval
    from server.salience.worker import evaluate_one

    client = bare_app.test_client()
    image = upload_ok(client, astronaut_png)
    started = _search(client, image["id"])
    params = SalienceParams.from_dict(started["parameters"]["params"])
    pixels = resize_to_max(load_image(astronaut_png), 64)
    analysis = analyse(pixels, params)
    genome = random_genome(analysis, params, rng=np.random.default_rng(1))
    with bare_app.app_context():
        db = get_db()
        job = db.get(Job, started["id"])
        job.status = "running"
        row = SalienceEval(id=new_id(), job_id=job.id, generation=0, genome_hash="x" * 64,
                           genome=genome.to_dict(), status="queued")
        db.add(row)
        db.commit()
        assert evaluate_one(row.id) == "done"
        assert evaluate_one(row.id) == "skipped"          # a duplicate delivery
        db.expire_all()
        stored = db.get(SalienceEval, row.id)
        fit, edges = evaluate_genome(analysis, params, Genome.from_dict(genome.to_dict()))
        assert stored.fitness == pytest.approx(fit, abs=1e-9)
        np.testing.assert_array_equal(unpack_edges(stored.edges), edges)


class _Killed(BaseException):
    """Stands for the process dying: no ``except Exception`` handler runs."""


def test_killed_worker_mid_generation_resumes_from_the_stored_generation(make_app,
                                                                       astronaut_png,
                                                                       monkeypatch):
    """The worker dies inside generation 2; the watchdog requeues the job and the next
    attempt resumes from generation 1's stored state, evaluating only what was lost,
    with the result of an uninterrupted search."""
    import datetime as dt

    from server.models import SalienceEval, SalienceJob, utcnow
    from server.paintings.recovery import check_jobs
    from server.paintings.worker import run_job
    from server.salience import worker as salience_worker

    app = make_app(JOB_STALE_AFTER=1, SALIENCE_PUBLISH=False)
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    reference = _search(client, image["id"], generations=3)
    interrupted = _search(client, image["id"], generations=3)
    with app.app_context():
        assert run_job(reference["id"]) == "done"
    calls = {"n": 0}
    real = salience_worker._evaluate_row

    def dies_in_generation_2(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 5 + 4 + 2:           # the first population, generation 1, 1 of 4
            raise _Killed()
        return real(*args, **kwargs)

    monkeypatch.setattr(salience_worker, "_evaluate_row", dies_in_generation_2)
    with app.app_context(), pytest.raises(_Killed):
        run_job(interrupted["id"])
    monkeypatch.setattr(salience_worker, "_evaluate_row", real)
    from server.db import get_db

    with app.app_context():
        db = get_db()
        row = db.get(SalienceJob, interrupted["id"])
        assert row.generation == 1 and len(row.history) == 2 and row.state
        states = db.query(SalienceEval.status).filter_by(job_id=interrupted["id"]).all()
        # generation 0's rows are dropped; generation 1 and one of 2 are kept
        assert sorted(s for (s,) in states).count("done") == 4 + 1
        assert ("running",) in states                            # the painting in flight
        later = utcnow() + dt.timedelta(seconds=5)
        assert check_jobs(now=later)["requeued"] == [interrupted["id"]]
    import time
    time.sleep(1.2)                             # the lost evaluation's claim goes stale
    with app.app_context():
        assert run_job(interrupted["id"]) == "done"
    ref = client.get(f"/api/v1/salience/paintings/{reference['id']}").get_json()
    got = client.get(f"/api/v1/salience/paintings/{interrupted['id']}").get_json()
    assert got["status"] == "done" and got["attempts"] == 2
    assert got["salience"]["fitness_history"] == ref["salience"]["fitness_history"]
    # The second attempt rendered again only what had no stored evaluation: generation
    # 1's children (to resume) and generation 2's one done painting were reused.
    t = got["timings"]
    assert t["evaluations"] == 5 + 4 + 4
    assert t["evaluated_by_driver"] == t["evaluations"] - 4 - 1
    assert client.get(got["links"]["png"]).data == client.get(ref["links"]["png"]).data


@pytest.mark.parametrize("backend", ["embedded", "redis"], indirect=True, scope="module")
def test_killed_worker_process_does_not_lose_the_search(make_app, astronaut_png, tmp_path):
    """Two ``painterly worker`` processes share a search; one is SIGKILLed mid-run (the
    driver or a helper, whichever it was): the other finishes it, every generation
    reported once and the best fitness never falling."""
    from serverkit import TERMINAL, kill_tree, log_tail, spawn, stop

    app = make_app()
    client = app.test_client()
    image = upload_ok(client, astronaut_png)
    logs = [tmp_path / "w1.log", tmp_path / "w2.log"]
    workers = [spawn("worker", app, log, "--concurrency", "1", "--loglevel", "WARNING")
               for log in logs]
    try:
        started = _search(client, image["id"], generations=12, population=6, window=50,
                          max_size=96)
        url = f"/api/v1/salience/paintings/{started['id']}"

        def body():
            return client.get(url).get_json()

        import time
        deadline = time.monotonic() + 240
        while (body()["salience"]["generation"] or 0) < 1:
            assert time.monotonic() < deadline, "\n".join(log_tail(p) for p in logs)
            time.sleep(0.05)
        kill_tree(workers[0])
        while body()["status"] not in TERMINAL:
            assert time.monotonic() < deadline, log_tail(logs[1])
            time.sleep(0.1)
    finally:
        for w in workers:
            stop(w)
    final = body()
    assert final["status"] == "done", (final, log_tail(logs[1]))
    history = final["salience"]["fitness_history"]
    assert [h["generation"] for h in history] == list(range(13))
    best = [h["best"] for h in history]
    assert all(b2 >= b1 for b1, b2 in zip(best, best[1:]))


def test_deleting_the_image_drops_its_kept_overlays(app, client, astronaut_png):
    from sqlalchemy import func, select

    from server.db import get_db
    from server.models import Blob

    image = upload_ok(client, astronaut_png)
    assert client.get(f"/api/v1/images/{image['id']}/salience").status_code == 200

    def kept():
        with app.app_context():
            return get_db().scalar(select(func.count()).select_from(Blob).where(
                Blob.cache_key.like(f"salience:{image['id']}:%")))

    from painter.salience import load_model

    # map, classes, class names and each class's probability
    assert kept() == 3 + len(load_model("default").classes)
    assert client.delete(f"/api/v1/images/{image['id']}").status_code == 204
    assert kept() == 0


# ------------------------------------------------------------------ the salience ordering
def test_salience_ordering_paints_what_the_engine_paints(client, astronaut_png):
    import re

    from painter.imageio import load_image
    from painter.painters.layered import paint
    from painter.style import Style
    from server.openapi import openapi_document
    from server.paintings.validation import ORDERING_PATTERN, VIDEO_ORDERING_PATTERN

    assert re.fullmatch(ORDERING_PATTERN, "salience")
    assert not re.fullmatch(VIDEO_ORDERING_PATTERN, "salience")
    doc = openapi_document()
    assert "salience" in json.dumps(doc)
    image = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/paintings", json={
        "image_id": image["id"], "painter": "layered", "ordering": "salience",
        "seed": 5, "max_size": 64})
    assert response.status_code == 202, response.get_data(as_text=True)
    done = wait_for(client, response.get_json()["id"])
    assert done["status"] == "done", done
    params = done["parameters"]
    assert params["ordering"] == "salience"
    photo = load_image(client.get(image["content_url"]).data)
    from painter.imageio import resize_to_max

    photo = resize_to_max(photo, 64)
    expected = paint(photo, Style.from_dict(params["style"]), seed=5, ordering="salience")
    assert client.get(done["links"]["strokes"]).data.decode() == expected.strokes_json()
    assert_json_error(client.post("/api/v1/paintings", json={
        "image_id": image["id"], "painter": "layered", "ordering": "salience@3"}),
        422, "invalid_value", "ordering")


def test_probability_overlay_of_each_class(client, squares):
    png, mask = squares
    image = upload_ok(client, png)
    body = client.get(f"/api/v1/images/{image['id']}/salience").get_json()
    by_name = {c["name"]: c for c in body["classes"]}
    assert "edge" in by_name and all("probability_url" in c for c in body["classes"])
    got = client.get(by_name["edge"]["probability_url"])
    assert got.status_code == 200 and got.mimetype == "image/png"
    rgba = np.asarray(Image.open(io.BytesIO(got.data)))
    assert rgba.shape == (64, 64, 4)
    colour = np.round(np.asarray(by_name["edge"]["color"]) * 255)
    assert np.all(np.abs(rgba[..., :3].astype(int) - colour.astype(int)) <= 1)
    alpha = rgba[..., 3].astype(float)
    outline, flat = mask == 2, mask == 1
    # Bright on the squares' outlines, dark on the flat insides and ground.
    assert alpha[outline].mean() > 3 * alpha[flat].mean() + 10, (alpha[outline].mean(),
                                                                   alpha[flat].mean())
    # Each class has its own map; a class the model lacks is a 404.
    others = [c for c in body["classes"] if c["name"] != "edge"]
    if others:
        other = client.get(others[0]["probability_url"]).data
        assert other != got.data
    base = f"/api/v1/images/{image['id']}/salience/probability"
    assert_json_error(client.get(f"{base}/nope.png"), 404, "not_found", "class_name")
    assert_json_error(client.get(f"{base}/edge.png?model=nope"), 422, "invalid_value", "model")
    assert client.get(f"/api/v1/images/{'0' * 32}/salience/probability/edge.png").status_code == 404
