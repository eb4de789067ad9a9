"""Fair scheduling across owners (issue 18, part 4): a light user's job is not
stuck behind a heavy user's backlog.  Ordering is asserted, never time."""

from __future__ import annotations

import time

from serverkit import start_painting, upload_ok, worker_for


def _rows(app):
    from sqlalchemy import select

    from server.db import database
    from server.models import Job

    with database(app).session() as session:
        return {j.id: j for j in session.scalars(select(Job))}


def test_the_fair_order_takes_turns_between_owners(bare_app, astronaut_png):
    from server.paintings.worker import Outcome
    from server.scheduling import JOB, fair_order, run_token

    def run_job(job_id):                        # one delivery of the job's message
        kind, _, outcome = run_token(JOB, job_id)
        assert kind == JOB
        return outcome

    heavy, light = bare_app.test_client(), bare_app.test_client()
    heavy_image = upload_ok(heavy, astronaut_png)["id"]
    heavy_jobs = [start_painting(heavy, heavy_image, max_size=16)["id"] for _ in range(5)]
    light_job = start_painting(light, upload_ok(light, astronaut_png)["id"], max_size=16)["id"]
    with bare_app.app_context():
        def order():
            return [item for _, item, _ in fair_order()]

        assert order() == heavy_jobs + [light_job]      # nobody started yet: by age
        assert run_job(heavy_jobs[0]) == Outcome.DONE
        # The heavy owner just had a turn: the light owner's job is next.
        assert order()[0] == light_job
        # A delivery of the heavy owner's second job runs the light owner's job.
        assert run_job(heavy_jobs[1]) == Outcome.DONE
    rows = _rows(bare_app)
    assert rows[light_job].status == "done" and rows[heavy_jobs[1]].status == "queued"
    with bare_app.app_context():
        # The message of the job already run is a token for the next one.
        assert run_job(light_job) == Outcome.DONE
        assert order() == heavy_jobs[2:]
    assert _rows(bare_app)[heavy_jobs[1]].status == "done"


def test_an_owner_flood_does_not_hold_back_a_light_user(make_app, astronaut_png):
    """A heavy owner floods (its quota stops it at MAX_ACTIVE_JOBS), then a light user
    submits one small job: on one worker thread it is the second job to start."""
    app = make_app(MAX_ACTIVE_JOBS=8)
    heavy, light = app.test_client(), app.test_client()
    image = upload_ok(heavy, astronaut_png)["id"]
    answers = [heavy.post("/api/v1/paintings", json={"image_id": image, "max_size": 48})
               for _ in range(20)]
    assert [a.status_code for a in answers].count(202) == 8
    assert {a.status_code for a in answers[8:]} == {429}
    heavy_ids = [a.get_json()["id"] for a in answers[:8]]
    light_id = start_painting(light, upload_ok(light, astronaut_png)["id"], max_size=16)["id"]
    with worker_for(app, concurrency=1):
        deadline = time.monotonic() + 300
        while any(r.status not in ("done", "failed") for r in _rows(app).values()):
            assert time.monotonic() < deadline, "the jobs did not finish"
            time.sleep(0.05)
    rows = _rows(app)
    order = sorted(rows, key=lambda i: rows[i].started_at)
    assert {rows[i].status for i in order} == {"done"}
    assert order.index(light_id) == 1, [("light" if i == light_id else "heavy") for i in order]
    assert order[0] == heavy_ids[0]
    assert sum(rows[i].attempts for i in order) == len(order)         # each ran once


def _candidates(app):
    from sqlalchemy import select

    from server.db import database
    from server.models import EvolutionCandidate

    with database(app).session() as session:
        return {c.id: c for c in session.scalars(select(EvolutionCandidate))}


def test_an_owners_evolution_renders_take_turns_with_other_owners_work(bare_app,
                                                                      astronaut_png):
    """Render messages are tokens of the same fair order as paintings: behind a heavy
    owner's queued renders, a light owner's painting and renders run next."""
    from server.paintings.worker import Outcome
    from server.scheduling import JOB, RENDER, fair_order, run_token

    def render_candidate(candidate_id):          # one delivery of the render's message
        kind, _, outcome = run_token(RENDER, candidate_id)
        return "painted" if kind == JOB and outcome == Outcome.DONE else outcome

    heavy, light = bare_app.test_client(), bare_app.test_client()
    heavy_evo = heavy.post("/api/v1/evolutions", json={
        "image_id": upload_ok(heavy, astronaut_png)["id"], "seed": 1}).get_json()
    heavy_ids = [c["id"] for c in heavy_evo["candidates"]]
    assert len(heavy_ids) >= 6
    light_image = upload_ok(light, astronaut_png)["id"]
    light_job = start_painting(light, light_image, max_size=16)["id"]
    with bare_app.app_context():
        # Nobody started yet: by age, the heavy owner's renders first.
        assert [item for _, item, _ in fair_order()][:len(heavy_ids)] == heavy_ids
        assert render_candidate(heavy_ids[0]) == "done"
        # The heavy owner just had a turn: the next render token paints the light job.
        assert fair_order()[0][:2] == (JOB, light_job)
        assert render_candidate(heavy_ids[1]) == "painted"
        assert _rows(bare_app)[light_job].status == "done"
        # The light owner's renders too take turns with the heavy owner's.
        light_evo = light.post("/api/v1/evolutions", json={"image_id": light_image,
                                                            "seed": 2}).get_json()
        light_ids = [c["id"] for c in light_evo["candidates"]]
        assert render_candidate(heavy_ids[2]) == "done"      # heavy: last started longest ago
        assert fair_order()[0][0] == RENDER and fair_order()[0][1] in light_ids
        assert render_candidate(heavy_ids[3]) == "done"
        cands = _candidates(bare_app)
        assert cands[light_ids[0]].status == "done" and cands[heavy_ids[3]].status == "queued"
        # A painting message is a token for renders as well (its job ran already).
        assert run_token(JOB, light_job)[:2] == (RENDER, heavy_ids[1])
        cands = _candidates(bare_app)
        assert [cands[i].status for i in heavy_ids[:4]] == ["done", "done", "done", "queued"]


def test_a_heavy_evolution_does_not_hold_back_a_light_users_painting(make_app,
                                                                     astronaut_png):
    """One worker thread, a heavy owner's evolution of many queued renders, then a light
    owner's painting: it starts after at most two of those renders."""
    app = make_app(EVOLVE_PREVIEW_SIZE=64)
    heavy, light = app.test_client(), app.test_client()
    evo = heavy.post("/api/v1/evolutions", json={
        "image_id": upload_ok(heavy, astronaut_png)["id"], "seed": 3}).get_json()
    light_id = start_painting(light, upload_ok(light, astronaut_png)["id"], max_size=16)["id"]
    renders = [c["id"] for c in evo["candidates"]]
    with worker_for(app, concurrency=1):
        deadline = time.monotonic() + 300
        while _rows(app)[light_id].status not in ("done", "failed"):
            assert time.monotonic() < deadline, "the light painting did not finish"
            time.sleep(0.05)
    started = _rows(app)[light_id].started_at
    cands = _candidates(app)
    before = [i for i in renders if cands[i].started_at is not None
              and cands[i].started_at < started]
    assert _rows(app)[light_id].status == "done"
    assert len(before) <= 2, f"{len(before)} of {len(renders)} renders ran first"
