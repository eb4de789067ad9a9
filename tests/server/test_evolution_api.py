"""The evolutions API (issue 6) against a REAL Celery worker: candidates rendered
as a group of tasks, ratings, races, undo, finish -> full-size painting job."""

from __future__ import annotations

import io
import threading

import numpy as np
import pytest
from PIL import Image
from serverkit import assert_json_error, base_config, upload_ok, wait_for

PREVIEW = 96


@pytest.fixture(scope="module")
def app(backend, tmp_path_factory, clean_env):
    """The module's app: small previews and population, so generations are quick."""
    from server import create_app
    from server.db import database

    app = create_app(base_config(EVOLVE_PREVIEW_SIZE=PREVIEW, EVOLVE_POPULATION=300,
                                 **backend.config()),
                     instance_path=tmp_path_factory.mktemp("instance"))
    yield app
    database(app).dispose()


def _create(client, image_id, **fields):
    response = client.post("/api/v1/evolutions", json={"image_id": image_id, **fields})
    assert response.status_code == 201, response.get_data(as_text=True)
    assert response.headers["Location"].endswith(response.get_json()["id"])
    return response.get_json()


def _wait_ready(client, evo_id, timeout=120):
    import time

    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/v1/evolutions/{evo_id}").get_json()
        if body["status"] in ("ready", "failed"):
            assert body["status"] == "ready", body
            return body
        assert time.monotonic() < deadline, body
        time.sleep(0.05)


def _rate(client, evo_id, candidate_id, score):
    return client.post(f"/api/v1/evolutions/{evo_id}/ratings",
                       json={"candidate_id": candidate_id, "score": score})


@pytest.fixture
def image_id(client, astronaut_png):
    return upload_ok(client, astronaut_png)["id"]


@pytest.fixture
def any_image(client, astronaut_png_any):
    """``(id, (H, W))`` of the astronaut uploaded on each test canvas (square, then odd)."""
    png, shape = astronaut_png_any
    return upload_ok(client, png)["id"], shape


def test_create_renders_nine_candidates_as_pngs(client, any_image):
    image_id, (height, width) = any_image
    evo = _create(client, image_id, space="segmentation", seed=7)
    assert evo["generation"] == 0 and evo["space"] == "segmentation" and evo["seed"] == 7
    assert len(evo["candidates"]) == 9
    for cand in evo["candidates"]:
        assert cand["status"] in ("queued", "running", "done")
        assert len(cand["genome"]) == 8 and set(cand["params"]) == set(evo["parameter_names"])
    assert evo["fitness_history"][0]["generation"] == 0
    ready = _wait_ready(client, evo["id"])
    assert [c["id"] for c in ready["candidates"]] == [c["id"] for c in evo["candidates"]]
    pngs = set()
    for cand in ready["candidates"]:
        response = client.get(cand["image_url"])
        assert response.status_code == 200 and response.mimetype == "image/png"
        picture = Image.open(io.BytesIO(response.data))
        assert max(picture.size) == PREVIEW
        assert picture.size[0] / picture.size[1] == pytest.approx(width / height, rel=0.05)
        pngs.add(response.data)
        assert client.get(cand["image_url"],
                          headers={"If-None-Match": response.headers["ETag"]}).status_code == 304
    assert len(pngs) == 9


def test_preset_space_evolves_style_fields(client, image_id):
    evo = _create(client, image_id, space="impressionist", seed=3)
    ready = _wait_ready(client, evo["id"])
    assert "stroke_size" in ready["candidates"][0]["params"]
    assert len(ready["candidates"][0]["genome"]) == len(ready["parameter_names"])


def test_rating_gives_the_next_generation_of_new_distinct_candidates(client, image_id):
    evo = _wait_ready(client, _create(client, image_id, seed=11)["id"])
    first = evo["candidates"]
    response = _rate(client, evo["id"], first[4]["id"], 0.8)
    assert response.status_code == 200, response.get_data(as_text=True)
    nxt = response.get_json()
    assert nxt["generation"] == 1
    assert len(nxt["candidates"]) == 9
    assert not {c["id"] for c in nxt["candidates"]} & {c["id"] for c in first}
    genomes = {tuple(c["genome"]) for c in nxt["candidates"]}
    assert len(genomes) == 9
    assert not genomes & {tuple(c["genome"]) for c in first}
    assert nxt["ratings"] == [{**nxt["ratings"][0], "candidate_id": first[4]["id"],
                               "genome": first[4]["genome"], "score": 0.8, "generation": 0}]
    assert [h["generation"] for h in nxt["fitness_history"]] == [0, 1]
    ready = _wait_ready(client, evo["id"])
    assert all(client.get(c["image_url"]).status_code == 200 for c in ready["candidates"])
    # A candidate of generation 0 is stale now.
    assert_json_error(_rate(client, evo["id"], first[0]["id"], 0.5), 409, "stale_candidate")
    assert_json_error(_rate(client, evo["id"], "0" * 32, 0.5), 409, "stale_candidate")


@pytest.mark.parametrize("raw, status, field", [
    ('{"candidate_id": "%s", "score": NaN}', 422, "score"),
    ('{"candidate_id": "%s", "score": 1.5}', 422, "score"),
    ('{"candidate_id": "%s", "score": -1.0001}', 422, "score"),
    ('{"candidate_id": "%s", "score": Infinity}', 422, "score"),
    ('{"candidate_id": "%s", "score": "NaN"}', 400, "score"),
    ('{"candidate_id": "%s", "score": true}', 400, "score"),
    ('{"candidate_id": "%s"}', 400, "score"),
    ('{"candidate_id": "%s", "score": 0.5, "extra": 1}', 400, "extra"),
])
def test_bad_scores_are_refused(bare_client, astronaut_png, raw, status, field):
    image = upload_ok(bare_client, astronaut_png)["id"]
    evo = _create(bare_client, image)
    response = bare_client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                                data=raw % evo["candidates"][0]["id"],
                                content_type="application/json")
    assert_json_error(response, status, field=field)
    again = bare_client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
    assert again["generation"] == 0 and again["ratings"] == []


def test_a_search_of_a_painter_by_name(client, any_image):
    """``painter`` names the painter searched: the same session as its legacy
    ``space``, candidates that say their painter and parameters, previews that
    are the registry's paintings of them, and a finish that paints them."""
    from painter.imageio import load_image, resize_to_max
    from painter.painters.registry import paint_with
    from painter.studio import work_shape

    image_id, (height, width) = any_image
    evo = _create(client, image_id, painter="segmentation", seed=7)
    assert (evo["space"], evo["painter"], evo["preset"]) == ("segmentation", "segmentation",
                                                             None)
    legacy = _create(client, image_id, space="segmentation", seed=7)
    assert [c["genome"] for c in legacy["candidates"]] == \
        [c["genome"] for c in evo["candidates"]]
    names = [p["name"] for p in client.get("/api/v1/painters/segmentation")
             .get_json()["parameters"]]
    assert evo["parameter_names"] == names
    for cand in evo["candidates"]:
        assert cand["painter"] == "segmentation" and list(cand["params"]) == names
    ready = _wait_ready(client, evo["id"])
    photo = resize_to_max(load_image(client.get(f"/api/v1/images/{image_id}/content").data),
                          PREVIEW)
    for cand in ready["candidates"][:3]:
        preview = load_image(client.get(cand["image_url"]).data)
        expected = paint_with(cand["painter"], photo, cand["params"], seed=7)
        assert np.array_equal(preview, load_image(expected.to_png()))
    chosen = ready["candidates"][4]
    response = client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                           json={"candidate_id": chosen["id"], "max_size": 128})
    assert response.status_code == 202, response.get_data(as_text=True)
    done = wait_for(client, response.get_json()["id"])
    assert done["status"] == "done", done
    assert done["parameters"]["painter"] == "segmentation"
    assert done["parameters"]["params"] == chosen["params"]
    # The same painting through POST /paintings, from what the candidate says.
    again = client.post("/api/v1/paintings", json={
        "image_id": image_id, "painter": chosen["painter"], "params": chosen["params"],
        "seed": done["parameters"]["seed"], "max_size": 128})
    assert again.status_code == 202, again.get_data(as_text=True)
    again = wait_for(client, again.get_json()["id"])
    assert client.get(again["links"]["png"]).data == client.get(done["links"]["png"]).data
    assert (done["height"], done["width"]) == work_shape((height, width), 128)


def test_a_layered_preset_by_painter_is_its_space(client, image_id):
    by_painter = _create(client, image_id, painter="layered", preset="van-gogh", seed=3)
    legacy = _create(client, image_id, space="van-gogh", seed=3)
    assert (by_painter["space"], by_painter["painter"], by_painter["preset"]) == \
        ("van-gogh", "layered", "van-gogh")
    assert by_painter["parameter_names"] == legacy["parameter_names"]
    assert [c["genome"] for c in by_painter["candidates"]] == \
        [c["genome"] for c in legacy["candidates"]]
    assert all(c["painter"] == "layered" for c in legacy["candidates"])
    # Without a preset: the painter's defaults, searched from a uniform population.
    plain = _create(client, image_id, painter="layered", seed=3)
    assert (plain["space"], plain["preset"]) == ("layered", None)
    assert {c["params"]["light_azimuth"] for c in plain["candidates"]} == {135.0}


def test_bad_create_requests(bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)["id"]
    post = lambda body: bare_client.post("/api/v1/evolutions", json=body)  # noqa: E731
    assert_json_error(post({"image_id": image, "space": "cubism"}), 422, "invalid_value",
                      "space")
    assert_json_error(post({"image_id": image, "painter": "cubism"}), 422, "invalid_value",
                      "painter")
    assert_json_error(post({"image_id": image, "painter": 5}), 400, "invalid_request",
                      "painter")
    assert_json_error(post({"image_id": image, "painter": "segmentation",
                            "space": "segmentation"}), 400, "invalid_request", "space")
    assert_json_error(post({"image_id": image, "preset": "van-gogh"}), 400, "invalid_request",
                      "preset")
    assert_json_error(post({"image_id": image, "painter": "segmentation",
                            "preset": "van-gogh"}), 422, "invalid_value", "preset")
    assert_json_error(post({"image_id": image, "painter": "layered", "preset": "cubism"}),
                      422, "invalid_value", "preset")
    assert_json_error(post({"image_id": image, "painter": "layered", "preset": 1}), 400,
                      "invalid_request", "preset")
    assert_json_error(post({"image_id": image, "seed": -1}), 422, "invalid_value", "seed")
    assert_json_error(post({"image_id": image, "seed": "x"}), 400, "invalid_request", "seed")
    assert_json_error(post({"image_id": image, "colour": 1}), 400, "invalid_request", "colour")
    assert_json_error(post({}), 400, "invalid_request", "image_id")
    assert_json_error(post({"image_id": "f" * 32}), 404, "not_found", "image_id")


def test_racing_ratings_one_wins_one_conflicts(bare_app, bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)["id"]
    evo = _create(bare_client, image, seed=5)
    token = bare_client.post("/api/v1/tokens").get_json()["token"]
    a, b = evo["candidates"][0]["id"], evo["candidates"][1]["id"]
    barrier = threading.Barrier(2)
    results = {}

    def rate(name, candidate_id, score):
        client = bare_app.test_client(use_cookies=False)
        barrier.wait()
        results[name] = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                                    json={"candidate_id": candidate_id, "score": score},
                                    headers={"Authorization": f"Bearer {token}"})

    for attempt in range(3):
        threads = [threading.Thread(target=rate, args=("a", a, 0.9)),
                   threading.Thread(target=rate, args=("b", b, -0.4))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        codes = sorted(r.status_code for r in results.values())
        assert codes == [200, 409], [r.get_data(as_text=True) for r in results.values()]
        loser = next(r for r in results.values() if r.status_code == 409)
        assert loser.get_json()["error"]["code"] in ("conflict", "stale_candidate")
        after = bare_client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
        assert after["generation"] == attempt + 1 and len(after["ratings"]) == attempt + 1
        a, b = after["candidates"][0]["id"], after["candidates"][1]["id"]


def test_other_owner_gets_404(app, client, image_id):
    evo = _create(client, image_id)
    other = app.test_client()
    base = f"/api/v1/evolutions/{evo['id']}"
    cand = evo["candidates"][0]
    assert_json_error(other.get(base), 404, "not_found")
    assert_json_error(other.post(base + "/ratings",
                                 json={"candidate_id": cand["id"], "score": 1}), 404)
    assert_json_error(other.post(base + "/undo"), 404)
    assert_json_error(other.post(base + "/finish"), 404)
    assert_json_error(other.get(cand["image_url"]), 404)
    assert_json_error(other.post("/api/v1/evolutions", json={"image_id": image_id}), 404,
                      field="image_id")


def test_undo_restores_the_previous_generation(client, image_id):
    evo = _wait_ready(client, _create(client, image_id, seed=21)["id"])
    base = f"/api/v1/evolutions/{evo['id']}"
    assert_json_error(client.post(base + "/undo"), 409, "nothing_to_undo")
    one = _rate(client, evo["id"], evo["candidates"][2]["id"], 0.6).get_json()
    two = _rate(client, evo["id"], one["candidates"][0]["id"], -0.3).get_json()
    assert two["generation"] == 2
    back = client.post(base + "/undo")
    assert back.status_code == 200, back.get_data(as_text=True)
    back = back.get_json()
    assert back["generation"] == 1 and len(back["ratings"]) == 1
    assert [c["id"] for c in back["candidates"]] == [c["id"] for c in one["candidates"]]
    assert [h["generation"] for h in back["fitness_history"]] == [0, 1]
    # Generation 2's candidates are stale again; generation 1's can be rated again.
    assert_json_error(_rate(client, evo["id"], two["candidates"][0]["id"], 0.1), 409,
                      "stale_candidate")
    again = _rate(client, evo["id"], one["candidates"][0]["id"], -0.3).get_json()
    assert [c["genome"] for c in again["candidates"]] == [c["genome"] for c in two["candidates"]]
    client.post(base + "/undo")
    client.post(base + "/undo")
    zero = client.get(base).get_json()
    assert zero["generation"] == 0 and zero["ratings"] == []
    assert [c["id"] for c in zero["candidates"]] == [c["id"] for c in evo["candidates"]]
    assert zero["status"] == "ready"


def test_same_seed_and_ratings_give_the_same_genomes(client, image_id):
    runs = []
    for _ in range(2):
        evo = _create(client, image_id, seed=1234)
        genomes = [[c["genome"] for c in evo["candidates"]]]
        for step, score in enumerate((0.7, -0.5, 0.2)):
            evo = _rate(client, evo["id"], evo["candidates"][step]["id"], score).get_json()
            genomes.append([c["genome"] for c in evo["candidates"]])
        runs.append((genomes, evo["fitness_history"]))
    assert runs[0] == runs[1]
    other = _create(client, image_id, seed=1235)
    assert [c["genome"] for c in other["candidates"]] != runs[0][0][0]


@pytest.mark.parametrize("space", ["segmentation", "impressionist"])
def test_finish_paints_at_full_size(client, any_image, space):
    image_id, (height, width) = any_image
    evo = _wait_ready(client, _create(client, image_id, space=space, seed=2)["id"])
    evo = _rate(client, evo["id"], evo["candidates"][1]["id"], 0.9).get_json()
    chosen = evo["candidates"][3]
    response = client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                           json={"candidate_id": chosen["id"], "max_size": 256})
    assert response.status_code == 202, response.get_data(as_text=True)
    job = response.get_json()
    assert response.headers["Location"].endswith(job["id"])
    done = wait_for(client, job["id"])
    assert done["status"] == "done", done
    assert (done["width"], done["height"]) == (width, height)   # never enlarged
    png = client.get(done["links"]["png"])
    assert png.status_code == 200 and Image.open(io.BytesIO(png.data)).size == (width, height)
    assert done["parameters"]["seed"] == 2
    # What "Use these settings" loads: the candidate's painter and parameters.
    assert done["parameters"]["painter"] == chosen["painter"] == evo["painter"]
    assert done["parameters"]["params"] == chosen["params"]
    if space == "segmentation":
        assert done["parameters"]["painter"] == "segmentation"
        assert done["parameters"]["preset"] is None and done["parameters"]["style"] is None
        # The served files are the engine's, SVG ground included.
        from painter.imageio import load_image
        from painter.painters.segmentation import (
            SegmentationParams,
            paint_segmented,
            prepare,
        )

        photo = load_image(client.get(f"/api/v1/images/{image_id}/content").data)
        expected = paint_segmented(prepare(photo, max_size=256),
                                   SegmentationParams.from_genome(chosen["genome"]), seed=2)
        assert client.get(done["links"]["svg"]).data.decode() == expected.to_svg()
        assert np.array_equal(load_image(png.data), load_image(expected.to_png()))
    else:
        assert done["parameters"]["painter"] == "layered"
        assert done["parameters"]["preset"] == space
        assert done["parameters"]["style"] == chosen["params"]
    after = client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
    assert after["painting_id"] == job["id"]
    assert_json_error(client.post(f"/api/v1/evolutions/{evo['id']}/finish",
                                  json={"candidate_id": "a" * 32}), 404, field="candidate_id")


def test_finish_is_once_and_ends_the_session(client, image_id):
    """Issue 18: each repeated finish queued another full painting, and a finished
    session took more ratings."""
    evo = _create(client, image_id, seed=3)
    # Without a candidate: the GA's best genome.
    first = client.post(f"/api/v1/evolutions/{evo['id']}/finish")
    assert first.status_code == 202, first.get_data(as_text=True)
    job = first.get_json()
    for body in ({}, {"candidate_id": evo["candidates"][2]["id"]}):
        again = client.post(f"/api/v1/evolutions/{evo['id']}/finish", json=body)
        assert again.status_code == 202 and again.get_json()["id"] == job["id"]
    assert [p["id"] for p in client.get("/api/v1/paintings").get_json()["paintings"]
            if p["id"] == job["id"]] == [job["id"]]
    error = assert_json_error(_rate(client, evo["id"], evo["candidates"][0]["id"], 0.5), 409,
                              "finished")
    assert "finished" in error["message"]
    assert_json_error(client.post(f"/api/v1/evolutions/{evo['id']}/undo"), 409, "finished")
    after = client.get(f"/api/v1/evolutions/{evo['id']}").get_json()
    assert after["painting_id"] == job["id"] and after["generation"] == 0
    assert wait_for(client, job["id"])["status"] == "done"
    # Once its painting is deleted, a finish paints again.
    assert client.delete(job["links"]["self"]).status_code == 204
    repainted = client.post(f"/api/v1/evolutions/{evo['id']}/finish", json={})
    assert repainted.status_code == 202 and repainted.get_json()["id"] != job["id"]


def test_render_task_is_idempotent(bare_app, bare_client, astronaut_png):
    from server.evolutions.render import render_candidate

    image = upload_ok(bare_client, astronaut_png)["id"]
    evo = _create(bare_client, image, seed=9)
    cid = evo["candidates"][0]["id"]
    with bare_app.app_context():
        assert render_candidate(cid) == "done"
        assert render_candidate(cid) == "skipped"
        assert render_candidate("0" * 32) == "skipped"
        cache = bare_app.extensions["painterly.evolve_cache"]
        assert render_candidate(evo["candidates"][1]["id"]) == "done"
        assert cache.hits >= 1          # the prepared segmentation is reused
    first = bare_client.get(evo["candidates"][0]["image_url"])
    assert first.status_code == 200
    assert_json_error(bare_client.get(evo["candidates"][2]["image_url"]), 409, "not_ready")
    pixels = np.asarray(Image.open(io.BytesIO(first.data)))
    assert pixels.shape == (PREVIEW, PREVIEW, 3)


def test_converged_is_the_engines_rule(app, client, image_id, monkeypatch):
    """Issue 9 part 3: the API had its own copy of the convergence rule.  At every
    step it must say what InteractiveGA.converged says, and follow the engine."""
    from painter.search import InteractiveGA
    from server.db import database
    from server.models import Evolution

    evo = _create(client, image_id, seed=5)
    said = []
    for step in range(7):
        with database(app).session() as session:
            state = session.get(Evolution, evo["id"]).state
        assert evo["converged"] == InteractiveGA.from_dict(state).converged(), step
        said.append(evo["converged"])
        if step < 6:
            # Amber (0) every time: the fitness stays flat, so the search stops.
            response = _rate(client, evo["id"], evo["candidates"][0]["id"], 0.0)
            assert response.status_code == 200, response.get_data(as_text=True)
            evo = response.get_json()
    assert said == [False] * 5 + [True] * 2
    monkeypatch.setattr("painter.search.operators.has_converged", lambda history, **kw: False)
    assert client.get(f"/api/v1/evolutions/{evo['id']}").get_json()["converged"] is False


# ------------------------------------------------ issue 15: models, options, steps
def test_bad_search_options_are_4xx(bare_client, astronaut_png):
    image = upload_ok(bare_client, astronaut_png)["id"]
    post = lambda body: bare_client.post("/api/v1/evolutions",  # noqa: E731
                                         json={"image_id": image, **body})
    assert_json_error(post({"search": {"model": "bayes"}}), 422, "invalid_value",
                      "search.model")
    assert_json_error(post({"search": {"model": 1}}), 400, "invalid_request", "search.model")
    assert_json_error(post({"search": {"temperature": 1}}), 400, "invalid_request",
                      "search.temperature")
    assert_json_error(post({"search": "gp"}), 400, "invalid_request", "search")
    assert_json_error(post({"search": {"beta": -1}}), 422, "invalid_value", "search.beta")
    assert_json_error(post({"search": {"beta": "high"}}), 400, "invalid_request",
                      "search.beta")
    assert_json_error(post({"search": {"population_size": 2.5}}), 400, "invalid_request",
                      "search.population_size")
    assert_json_error(post({"search": {"population_size": 5}}), 422, "invalid_value",
                      "search.population_size")
    assert_json_error(post({"search": {"acquisition": "greedy"}}), 422, "invalid_value",
                      "search.acquisition")
    assert_json_error(post({"preview_size": 10}), 422, "invalid_value", "preview_size")
    assert_json_error(post({"preview_size": "big"}), 400, "invalid_request", "preview_size")


def test_the_papers_literal_algorithm_is_selectable(client, image_id):
    from painter.search import InteractiveGA

    literal = {"model": "eq15", "sigma": 0.1, "selection": "fitness"}
    evo = _create(client, image_id, seed=3, search=literal, preview_size=64)
    assert evo["preview_size"] == 64
    assert {k: evo["search"][k] for k in literal} == literal
    default = _create(client, image_id, seed=3)
    assert default["search"]["model"] == "gp" and default["preview_size"] == PREVIEW
    # the same seed, another model: other candidates, each what the engine gives
    with client.application.app_context():
        from server.db import get_db
        from server.models import Evolution

        for body in (evo, default):
            state = get_db().get(Evolution, body["id"]).state
            ga = InteractiveGA.from_dict(state)
            assert [c.genome.tolist() for c in ga.candidates] == \
                [c["genome"] for c in body["candidates"]]


def test_several_ratings_in_one_step_and_undo(client, image_id):
    evo = _wait_ready(client, _create(client, image_id, seed=8)["id"])
    first = [c["id"] for c in evo["candidates"]]
    response = client.post(f"/api/v1/evolutions/{evo['id']}/ratings", json={"ratings": [
        {"candidate_id": first[0], "score": 0.7}, {"candidate_id": first[4], "score": -0.6}]})
    assert response.status_code == 200, response.get_data(as_text=True)
    nxt = response.get_json()
    assert nxt["generation"] == 1 and len(nxt["ratings"]) == 2
    assert [r["candidate_id"] for r in nxt["ratings"]] == [first[0], first[4]]
    assert all(r["image_url"].endswith(f"{r['candidate_id']}.png") for r in nxt["ratings"])
    assert nxt["ratings"][0]["params"] == evo["candidates"][0]["params"]
    bad = client.post(f"/api/v1/evolutions/{evo['id']}/ratings", json={"ratings": [
        {"candidate_id": nxt["candidates"][0]["id"], "score": 0.1},
        {"candidate_id": nxt["candidates"][0]["id"], "score": 0.2}]})
    assert_json_error(bad, 422, "invalid_value", "ratings")
    bad = client.post(f"/api/v1/evolutions/{evo['id']}/ratings", json={"ratings": []})
    assert_json_error(bad, 400, "invalid_request", "ratings")
    bad = client.post(f"/api/v1/evolutions/{evo['id']}/ratings", json={"ratings": [
        {"candidate_id": nxt["candidates"][0]["id"], "score": 3}]})
    assert_json_error(bad, 422, "invalid_value", "ratings[0].score")
    back = client.post(f"/api/v1/evolutions/{evo['id']}/undo").get_json()
    assert back["generation"] == 0 and back["ratings"] == []
    assert [c["id"] for c in back["candidates"]] == first


def test_an_expert_rates_literal_settings(client, image_id):
    evo = _create(client, image_id, painter="layered", preset="impressionist", seed=2)
    response = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                           json={"params": {"opacity": 0.55}, "score": 0.9})
    assert response.status_code == 200, response.get_data(as_text=True)
    body = response.get_json()
    rating = body["ratings"][0]
    assert rating["candidate_id"] is None and rating["image_url"] is None
    assert rating["params"]["opacity"] == pytest.approx(0.55)
    assert body["generation"] == 1
    bad = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                      json={"params": {"no_such": 1}, "score": 0.5})
    assert bad.status_code == 422 and bad.get_json()["error"]["code"] == "invalid_value"
    bad = client.post(f"/api/v1/evolutions/{evo['id']}/ratings",
                      json={"params": {"opacity": 0.5}})
    assert_json_error(bad, 400, "invalid_request", "score")
