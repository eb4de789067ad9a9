"""Uploads keep the original bytes: one guarded decode checks them and makes the
thumbnail; the display copy is the original when a browser shows it as the engine
sees it, else a PNG made once."""

from __future__ import annotations

import io
import pathlib

import numpy as np
from PIL import Image
from serverkit import assert_json_error, upload, upload_ok

GRACE_HOPPER = pathlib.Path(__file__).parents[1] / "data" / "grace_hopper.jpg"


def _decoded(data):
    from painter.imageio import load_image

    return load_image(data)


def test_a_photo_is_stored_byte_for_byte_with_a_thumbnail(client):
    original = GRACE_HOPPER.read_bytes()
    body = upload_ok(client, original, filename="grace.jpg")
    content = client.get(body["content_url"])
    assert content.data == original and content.mimetype == "image/jpeg"
    assert content.headers["Content-Disposition"].endswith(f'image-{body["id"]}.jpg"')
    thumb = client.get(body["thumbnail_url"])
    assert thumb.status_code == 200 and thumb.mimetype == "image/jpeg"
    small = _decoded(thumb.data)
    assert max(small.shape[:2]) == min(512, max(body["width"], body["height"]))
    assert abs(small.shape[1] / small.shape[0] - body["width"] / body["height"]) < 0.02


def test_a_png_whose_exif_turns_it_is_displayed_turned(client):
    pixels = np.zeros((20, 40, 3), np.uint8)
    pixels[:, :20] = 255                      # left half white as stored
    exif = Image.Exif()
    exif[0x0112] = 6                          # rotate 90° clockwise to display
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG", exif=exif.tobytes())
    body = upload_ok(client, buffer.getvalue())
    assert (body["width"], body["height"]) == (20, 40)
    assert client.get(body["content_url"]).data == buffer.getvalue()
    display = client.get(body["display_url"])
    assert display.mimetype == "image/png"
    with Image.open(io.BytesIO(display.data)) as im:
        assert im.size == (20, 40) and not im.getexif()
    shown = _decoded(display.data)
    assert shown[:18].mean() > 0.9 and shown[22:].mean() < 0.1
    # Made once: the second answer is the same blob.
    assert client.get(body["display_url"]).headers["ETag"] == display.headers["ETag"]


def test_a_tiff_is_displayed_as_png(client):
    rgb = (np.arange(83 * 61 * 3) % 251).astype(np.uint8).reshape(61, 83, 3)
    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, format="TIFF")
    body = upload_ok(client, buffer.getvalue(), filename="scan.tif")
    assert client.get(body["content_url"]).mimetype == "image/tiff"
    display = client.get(body["display_url"])
    assert display.mimetype == "image/png"
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(display.data))), rgb)


def test_an_image_stored_before_thumbnails_gets_one_on_request(app, client):
    from server.db import get_db
    from server.models import Image as ImageRow

    body = upload_ok(client, GRACE_HOPPER.read_bytes(), filename="grace.jpg")
    with app.app_context():
        db = get_db()
        row = db.get(ImageRow, body["id"])
        row.thumbnail_blob_id = row.display_blob_id = None
        db.commit()
    thumb = client.get(body["thumbnail_url"])
    assert thumb.status_code == 200 and _decoded(thumb.data).shape[1] <= 512
    assert client.get(body["display_url"]).data == GRACE_HOPPER.read_bytes()
    with app.app_context():
        row = get_db().get(ImageRow, body["id"])
        assert row.thumbnail_blob_id is not None and row.display_blob_id == row.blob_id


def test_caps_still_refuse_with_json(make_app):
    client = make_app(MAX_IMAGE_PIXELS=1000).test_client()
    error = assert_json_error(upload(client, GRACE_HOPPER.read_bytes(), filename="g.jpg"),
                              422, "invalid_image")
    assert error["field"] == "file" and "1,000" in error["message"]
    truncated = GRACE_HOPPER.read_bytes()[:4000]
    assert_json_error(upload(client, truncated, filename="g.jpg"), 422, "invalid_image")
