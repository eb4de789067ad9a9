"""Large exports (issue 18, part 2): the SVG / stroke JSON of a large painting is
built once by a worker (the download answers 202 + Retry-After until then),
stored as a file outside the database row, and streamed."""

from __future__ import annotations

import os
import time

from serverkit import start_painting, upload_ok, worker_for


def _done_painting(app, client, astronaut_png):
    from server.paintings.worker import Outcome, run_job

    image = upload_ok(client, astronaut_png)
    painting = start_painting(client, image["id"], max_size=64, seed=5)
    with app.app_context():
        assert run_job(painting["id"]) == Outcome.DONE
    return client.get(painting["links"]["self"]).get_json()


def test_a_large_export_is_built_once_by_a_worker_and_streamed(make_app, astronaut_png,
                                                               monkeypatch):
    import hashlib

    from server.db import database
    from server.models import Blob, Result
    from server.paintings import exports

    inline = make_app()
    expected = inline.test_client()
    reference = _done_painting(inline, expected, astronaut_png)
    app = make_app(EXPORT_INLINE_STROKES=0, BLOB_INLINE_MAX=1000)
    client = app.test_client()
    painting = _done_painting(app, client, astronaut_png)
    assert painting["stroke_count"] > 0
    published = []
    monkeypatch.setattr(exports, "_publish", lambda *args: published.append(args))
    for _ in range(3):                     # concurrent first downloads: one build
        response = client.get(painting["links"]["svg"])
        assert response.status_code == 202 and response.headers["Retry-After"] == "2"
        body = response.get_json()
        assert body["status"] == "building" and body["kind"] == "svg"
    assert published == [(painting["id"], "svg")]

    with app.app_context():
        assert exports.build_export(painting["id"], "svg") == "done"
        assert exports.build_export(painting["id"], "svg") == "skipped"
    with database(app).session() as session:
        blob_id = session.query(Result.blob_id).filter_by(job_id=painting["id"],
                                                         kind="svg").scalar()
        blob = session.get(Blob, blob_id)
        assert blob.path is not None and blob.size > 1000
        path = os.path.join(app.instance_path, "blobs", blob.path)
        assert os.path.getsize(path) == blob.size
        assert session.query(Blob).filter(Blob.kind == "export.pending").count() == 0
    response = client.get(painting["links"]["svg"])
    assert response.status_code == 200 and response.is_streamed
    data = response.get_data()
    assert response.headers["Content-Disposition"].startswith("attachment;")
    assert response.headers["ETag"].strip('"') == hashlib.sha256(data).hexdigest()
    # The same file the inline path gives for the same painting.
    same = expected.get(reference["links"]["svg"])
    assert same.status_code == 200 and same.data == data
    assert client.get(painting["links"]["svg"],
                      headers={"If-None-Match": response.headers["ETag"]}).status_code == 304
    assert data.startswith(b"<?xml") or data.startswith(b"<svg")
    # Deleting the painting deletes the file.
    assert client.delete(painting["links"]["self"]).status_code == 204
    assert not os.path.exists(path)


def test_a_worker_builds_the_export_the_download_asked_for(make_app, astronaut_png):
    app = make_app(EXPORT_INLINE_STROKES=0)
    client = app.test_client()
    painting = _done_painting(app, client, astronaut_png)
    assert client.get(painting["links"]["strokes"]).status_code == 202
    with worker_for(app, concurrency=1):
        deadline = time.monotonic() + 120
        while (response := client.get(painting["links"]["strokes"])).status_code == 202:
            assert time.monotonic() < deadline, "the export was never built"
            time.sleep(0.05)
    assert response.status_code == 200 and response.mimetype == "application/json"
    assert len(response.get_json()["strokes"]) == painting["stroke_count"]


def test_an_export_is_written_piece_by_piece_and_its_202_reports_the_progress(
        make_app, astronaut_png, monkeypatch):
    from server.paintings import exports

    app = make_app(EXPORT_INLINE_STROKES=0, EXPORT_CHUNK=7, BLOB_INLINE_MAX=100)
    client = app.test_client()
    painting = _done_painting(app, client, astronaut_png)
    total = painting["stroke_count"]
    assert total > 3 * 7
    monkeypatch.setattr(exports, "_publish", lambda *args: None)
    first = client.get(painting["links"]["strokes"]).get_json()
    assert first["progress"] == 0.0 and first["strokes_written"] == 0

    seen, sizes = [], []
    pieces = exports._pieces

    def watched(strokes, background, kind, chunk):
        for piece in pieces(strokes, background, kind, chunk):
            body = client.get(painting["links"]["strokes"]).get_json()
            seen.append((body["strokes_written"], body["progress"]))
            sizes.append(len(piece))
            yield piece

    monkeypatch.setattr(exports, "_pieces", watched)
    with app.app_context():
        assert exports.build_export(painting["id"], "strokes") == "done"
    written = [w for w, _ in seen]
    # Each piece is written (and counted) before the next is made: the count
    # climbs one chunk a piece, the fraction with it, and no piece holds more
    # than a chunk of strokes.
    assert written == [0, 0] + [min(total, 7 * k) for k in range(1, len(seen) - 1)]
    assert written[-1] == total
    assert all(abs(p - w / total) < 1e-3 for w, p in seen)
    assert len(seen) == 2 + -(-total // 7)
    response = client.get(painting["links"]["strokes"])
    assert response.status_code == 200
    document = response.get_json()
    assert len(document["strokes"]) == total
    assert max(sizes) < len(response.get_data()) / 3
