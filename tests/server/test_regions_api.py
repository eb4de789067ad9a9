"""Regions, multi-style paintings and field design through the HTTP API (issues 4
and 5), with the real embedded worker (SQLite + filesystem transport)."""

from __future__ import annotations

import base64
import io
import math

import numpy as np
import pytest
from painter_synth import ODD_FULL_SHAPES, shape_id
from PIL import Image
from serverkit import assert_json_error, png_bytes, start_painting, upload_ok, wait_for

METHODS = ("mean_shift", "slic", "felzenszwalb")


def _segments(client, image_id):
    return f"/api/v1/images/{image_id}/segmentations"


def _create(client, image_id, **body):
    response = client.post(_segments(client, image_id), json=body)
    assert response.status_code == 201, response.get_data(as_text=True)
    seg = response.get_json()
    assert response.headers["Location"].endswith(seg["url"])
    return seg


def _label_png(labels):
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(labels, np.uint16)).save(buffer, format="PNG")
    return buffer.getvalue()


def _read_labels(client, seg):
    response = client.get(seg["labels_url"])
    assert response.status_code == 200 and response.mimetype == "image/png"
    with Image.open(io.BytesIO(response.data)) as im:
        assert im.mode.startswith("I")
        return np.asarray(im).astype(np.int64)


def _png_array(data):
    with Image.open(io.BytesIO(data)) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGB")).astype(np.float64) / 255.0


def _saturation(rgb):
    hi, lo = rgb.max(axis=-1), rgb.min(axis=-1)
    return np.where(hi > 0, (hi - lo) / np.maximum(hi, 1e-9), 0.0)


@pytest.fixture
def photo(client, astronaut_png):
    return upload_ok(client, astronaut_png)


def _fit(shape, max_size):
    """(H, W) of ``shape`` with its longest side shrunk to ``max_size`` (never grown)."""
    height, width = shape
    factor = min(1.0, max_size / max(height, width))
    return max(1, round(height * factor)), max(1, round(width * factor))


def _halves(shape=(96, 96)):
    """A saturated red/green texture left, saturated blue/yellow texture right."""
    height, width = shape
    yy, xx = np.mgrid[0:height, 0:width]
    pattern = ((xx // 6 + yy // 6) % 2).astype(bool)
    image = np.zeros((height, width, 3), np.uint8)
    left, right = xx < width // 2, xx >= width // 2
    image[left & pattern] = (220, 30, 30)
    image[left & ~pattern] = (30, 200, 40)
    image[right & pattern] = (30, 40, 220)
    image[right & ~pattern] = (230, 210, 20)
    return image


# -------------------------------------------------------- segmentations
@pytest.mark.parametrize("method", METHODS)
def test_segmentation_by_each_method_covers_the_image(client, astronaut_png_any, method):
    png, (height, width) = astronaut_png_any
    photo = upload_ok(client, png)
    seg = _create(client, photo["id"], method=method, granularity=0.5)
    assert seg["method"] == method and seg["granularity"] == 0.5
    assert (seg["width"], seg["height"]) == (width, height) and seg["image_id"] == photo["id"]
    regions = seg["regions"]
    assert [r["id"] for r in regions] == list(range(len(regions))) and len(regions) >= 2
    assert sum(r["area"] for r in regions) == width * height
    assert all(len(r["color"]) == 3 and r["name"] for r in regions)
    labels = _read_labels(client, seg)
    assert labels.shape == (height, width)
    assert np.bincount(labels.ravel()).tolist() == [r["area"] for r in regions]
    assert client.get(seg["url"]).get_json() == seg
    overlay = client.get(seg["overlay_url"])
    assert overlay.status_code == 200 and overlay.mimetype == "image/png"
    with Image.open(io.BytesIO(overlay.data)) as im:
        assert im.mode == "RGBA" and im.size == (width, height)
        alpha = np.asarray(im)[..., 3]
    assert set(np.unique(alpha).tolist()) == {115, 255}


@pytest.mark.parametrize("method", METHODS)
def test_granularity_grows_the_region_count(client, photo, method):
    counts = [len(_create(client, photo["id"], method=method, granularity=g)["regions"])
              for g in (0.0, 0.5, 1.0)]
    assert counts[0] <= counts[1] <= counts[2] and counts[0] < counts[2], counts


def test_bad_segmentation_requests(client, photo):
    url = _segments(client, photo["id"])
    assert_json_error(client.post(url, json={"method": "kmeans"}), 422, "invalid_value",
                      "method")
    assert_json_error(client.post(url, json={"granularity": 1.5}), 422, "invalid_value",
                      "granularity")
    assert_json_error(client.post(url, json={"granularity": "fine"}), 400, "invalid_request",
                      "granularity")
    assert_json_error(client.post(url, json={"colour": 1}), 400, "invalid_request", "colour")
    assert_json_error(client.post(url, data="x", content_type="text/plain"), 415)


def test_label_png_round_trip_via_put(client, photo):
    seg = _create(client, photo["id"], method="slic", granularity=0.3)
    labels = np.zeros((96, 96), np.int64)
    labels[10:40, 5:60] = 1
    labels[50:, 50:] = 2
    response = client.put(seg["url"], data=_label_png(labels), content_type="image/png")
    assert response.status_code == 200, response.get_data(as_text=True)
    body = response.get_json()
    assert body["id"] == seg["id"] and body["method"] == "labels"
    assert [r["area"] for r in body["regions"]] == np.bincount(labels.ravel()).tolist()
    assert np.array_equal(_read_labels(client, body), labels)


def test_wrong_size_label_png_names_both_sizes(client, photo):
    seg = _create(client, photo["id"], method="slic", granularity=0.3)
    response = client.put(seg["url"], data=_label_png(np.zeros((40, 50))),
                          content_type="image/png")
    error = assert_json_error(response, 422, "invalid_value", "labels")
    assert "50x40" in error["message"] and "96x96" in error["message"]
    response = client.put(seg["url"], data=b"not a png at all", content_type="image/png")
    assert response.status_code in (415, 422)


def test_polygon_shapes_via_json(client, photo):
    square = [[20, 20], [59, 20], [59, 49], [20, 49]]
    seg = _create(client, photo["id"], shapes=[{"type": "polygon", "points": square,
                                                "name": "sky"}])
    assert seg["method"] == "shapes" and seg["granularity"] is None
    assert [r["name"] for r in seg["regions"]] == ["background", "sky"]
    labels = _read_labels(client, seg)
    assert labels[30, 40] == 1 and labels[5, 5] == 0 and labels[70, 40] == 0
    assert seg["regions"][1]["area"] == 40 * 30
    # PUT replays shapes too: a brush dab adds a third region.
    response = client.put(seg["url"], json={"shapes": [
        {"type": "polygon", "points": square},
        {"type": "brush", "points": [[80, 80]], "radius": 5}]})
    assert response.status_code == 200, response.get_data(as_text=True)
    assert len(response.get_json()["regions"]) == 3


def test_polygon_outside_the_image_is_refused(client, photo):
    url = _segments(client, photo["id"])
    response = client.post(url, json={"shapes": [
        {"type": "polygon", "points": [[10, 10], [20, 10], [15, 20]]},
        {"type": "polygon", "points": [[10, 10], [120, 10], [15, 20]]}]})
    error = assert_json_error(response, 422, "invalid_value", "shapes[1]")
    assert "point 1" in error["message"] and "120" in error["message"]
    assert_json_error(client.post(url, json={"shapes": "square"}), 400, "invalid_request",
                      "shapes")


def test_merge_regions(client, photo):
    labels = np.zeros((96, 96), np.int64)
    labels[:, 30:60] = 1
    labels[:, 60:] = 2
    labels[:20] = 3
    seg = _create(client, photo["id"], method="slic", granularity=0.3)
    client.put(seg["url"], data=_label_png(labels), content_type="image/png")
    response = client.post(seg["url"] + "/merge", json={"regions": [1, 3]})
    assert response.status_code == 200, response.get_data(as_text=True)
    merged = response.get_json()
    assert merged["id"] == seg["id"] and len(merged["regions"]) == 3
    after = _read_labels(client, merged)
    assert after[50, 40] == after[5, 5] == 1 and after[50, 10] == 0 and after[50, 80] == 2
    assert_json_error(client.post(seg["url"] + "/merge", json={"regions": [9]}), 422,
                      "invalid_value", "regions[0]")
    assert_json_error(client.post(seg["url"] + "/merge", json={"regions": "1,2"}), 400,
                      "invalid_request", "regions")


def test_another_owners_segmentation_is_not_found(app, client, photo, astronaut_png):
    seg = _create(client, photo["id"], method="slic", granularity=0.2)
    other = app.test_client()
    for url in (seg["url"], seg["labels_url"], seg["overlay_url"]):
        assert_json_error(other.get(url), 404, "not_found")
    assert_json_error(other.put(seg["url"], json={"shapes": []}), 404, "not_found")
    assert_json_error(other.post(seg["url"] + "/merge", json={"regions": [0]}), 404)
    # Naming it in a painting of the other owner's own image: not found either.
    mine = upload_ok(other, astronaut_png)
    response = other.post("/api/v1/paintings", json={
        "image_id": mine["id"],
        "regions": {"segmentation_id": seg["id"], "styles": {"0": {}}}})
    assert_json_error(response, 404, "not_found", "regions.segmentation_id")
    # The owner's segmentation of another image of theirs: 422.
    second = upload_ok(client, astronaut_png)
    response = client.post("/api/v1/paintings", json={
        "image_id": second["id"],
        "regions": {"segmentation_id": seg["id"], "styles": {"0": {}}}})
    assert_json_error(response, 422, "invalid_value", "regions.segmentation_id")


# ----------------------------------------------------- painting requests
def test_bad_design_inputs_in_a_painting_request(client, photo):
    seg = _create(client, photo["id"], shapes=[
        {"type": "polygon", "points": [[10, 10], [60, 10], [60, 60], [10, 60]]}])
    regions = {"segmentation_id": seg["id"], "styles": {"1": {"preset": "pointillist"}}}

    def post(**fields):
        return client.post("/api/v1/paintings", json={"image_id": photo["id"], **fields})

    assert_json_error(post(regions={**regions, "styles": {"7": {}}}), 422, "invalid_value",
                      "regions.styles.7")
    assert_json_error(post(regions={**regions, "styles": {}}), 422, "invalid_value",
                      "regions.styles")
    assert_json_error(post(regions={**regions, "styles": {"1": {"preset": "nope"}}}), 422,
                      "invalid_value", "regions.styles.1.preset")
    assert_json_error(post(regions={**regions, "styles": {"1": {"style": {"opacity": 7}}}}),
                      422, "invalid_value", "regions.styles.1.style.opacity")
    assert_json_error(post(regions={**regions, "styles": {"1": {"style": {"opacity": "x"}}}}),
                      400, "invalid_request", "regions.styles.1.style.opacity")
    assert_json_error(post(regions={**regions, "styles": []}), 400, "invalid_request",
                      "regions.styles")
    assert_json_error(post(regions={"segmentation_id": seg["id"]}), 400, "invalid_request",
                      "regions.styles")
    assert_json_error(post(regions={**regions, "segmentation_id": "0" * 32}), 404,
                      "not_found", "regions.segmentation_id")
    center = {"kind": "center", "x": 40, "y": 40}
    assert_json_error(post(elements=[center, {**center, "x": 120}]), 422, "invalid_value",
                      "elements[1].x")
    assert_json_error(post(elements=[{**center, "y": float("nan")}]), 422, "invalid_value",
                      "elements[0].y")
    assert_json_error(post(elements=[{**center, "x": "left"}]), 400, "invalid_request",
                      "elements[0].x")
    assert_json_error(post(elements=[{**center, "kind": "spiral"}]), 422, "invalid_value",
                      "elements[0].kind")
    assert_json_error(post(elements=[{**center, "size": 3}]), 400, "invalid_request",
                      "elements[0].size")
    assert_json_error(post(elements=[{**center, "region": 5}], regions=regions), 422,
                      "invalid_value", "elements[0].region")
    assert_json_error(post(elements={"kind": "center"}), 400, "invalid_request", "elements")
    assert_json_error(post(zero_field_regions=[0, 2], regions=regions), 422, "invalid_value",
                      "zero_field_regions[1]")
    assert_json_error(post(zero_field_regions=["sky"]), 400, "invalid_request",
                      "zero_field_regions[0]")


@pytest.mark.parametrize("shape", [(96, 96), (101, 151), (173, 111)], ids=shape_id)
def test_multi_style_painting_desaturates_only_the_background(client, shape):
    height, width = shape
    half = width // 2
    image = upload_ok(client, png_bytes(_halves(shape)))
    # Region 1 = the left half (foreground), region 0 = the right half (background).
    seg = _create(client, image["id"], shapes=[
        {"type": "polygon", "name": "foreground", "points": [
            [-0.5, -0.5], [half - 1, -0.5], [half - 1, height - 0.5], [-0.5, height - 0.5]]}])
    assert [r["area"] for r in seg["regions"]] == [(width - half) * height, half * height]
    common = dict(preset="kagaya-pointillism", seed=11, max_size=max(shape), lighting=False)
    single = start_painting(client, image["id"], **common)
    multi = start_painting(client, image["id"], **common, regions={
        "segmentation_id": seg["id"],
        "styles": {"0": {"preset": "kagaya-pointillism", "style": {"shift_saturation": -0.8}},
                   "1": {"preset": "kagaya-pointillism"}}})
    assert multi["parameters"]["regions"]["styles"]["0"]["style"]["shift_saturation"] == -0.8
    results = {}
    for name, job in (("single", single), ("multi", multi)):
        body = wait_for(client, job["id"])
        assert body["status"] == "done", body
        results[name] = _saturation(_png_array(client.get(body["links"]["png"]).data))
    # Leave out a margin of a few pixels along the boundary (anti-aliasing).
    fg, bg = np.s_[:, 4:half - 5], np.s_[:, half + 5:width - 4]
    fg_change = abs(results["multi"][fg].mean() - results["single"][fg].mean())
    bg_change = results["single"][bg].mean() - results["multi"][bg].mean()
    assert bg_change > 0.15, (bg_change, fg_change)
    assert fg_change < 0.05, (bg_change, fg_change)
    assert bg_change > 5 * fg_change


def test_style_map_preview(client, astronaut_png_any):
    png, shape = astronaut_png_any
    photo = upload_ok(client, png)
    seg = _create(client, photo["id"], shapes=[
        {"type": "polygon", "points": [[10, 10], [60, 10], [60, 60], [10, 60]]}])
    url = f"/api/v1/images/{photo['id']}/style-map"
    body = {"segmentation_id": seg["id"], "param": "stroke_size",
            "styles": {"0": {"style": {"stroke_size": 4}}, "1": {"style": {"stroke_size": 20}}}}
    response = client.post(url, json=body)
    assert response.status_code == 200, response.get_data(as_text=True)
    assert response.mimetype == "image/png"
    assert float(response.headers["X-Range-Min"]) == 4.0
    assert float(response.headers["X-Range-Max"]) == 20.0
    preview = _png_array(response.data)
    assert preview.shape == shape + (3,)
    assert not np.allclose(preview[30, 30], preview[80, 80])
    small = client.post(url, json={**body, "max_size": 32})
    assert _png_array(small.data).shape == _fit(shape, 32) + (3,)
    assert_json_error(client.post(url, json={**body, "param": "colour"}), 422,
                      "invalid_value", "param")
    assert_json_error(client.post(url, json={**body, "styles": {"4": {}}}), 422,
                      "invalid_value", "styles.4")
    # The same preview of a painting with regions, at the painting's size.
    job = start_painting(client, photo["id"], max_size=48, seed=3, regions={
        "segmentation_id": seg["id"], "styles": body["styles"]})
    response = client.get(f"/api/v1/paintings/{job['id']}/style-map?param=stroke_size")
    assert response.status_code == 200 and response.mimetype == "image/png"
    assert _png_array(response.data).shape == _fit(shape, 48) + (3,)
    assert float(response.headers["X-Range-Max"]) == 20.0
    assert_json_error(client.get(f"/api/v1/paintings/{job['id']}/style-map"), 400,
                      "invalid_request", "param")
    assert wait_for(client, job["id"])["status"] == "done"


@pytest.mark.parametrize("shape", ODD_FULL_SHAPES, ids=shape_id)
def test_two_presets_in_two_regions_on_an_odd_sized_photo(client, photo_png_at, shape):
    # Issue 9: 451 x 300 and 333 x 517 photos halve inexactly in the style
    # pyramid, where two presets differ in more parameters than OpenCV
    # resamples at once; the preview and the painting ended in a 500.
    from painter.style import get_preset

    height, width = shape
    image = upload_ok(client, photo_png_at(shape))
    assert (image["width"], image["height"]) == (width, height)
    left = width * 2 // 5
    seg = _create(client, image["id"], shapes=[{"type": "polygon", "name": "left", "points": [
        [-0.5, -0.5], [left - 1, -0.5], [left - 1, height - 0.5], [-0.5, height - 0.5]]}])
    assert [r["area"] for r in seg["regions"]] == [(width - left) * height, left * height]
    presets = {"0": "kagaya-pointillism", "1": "impressionist"}
    styles = {rid: {"preset": name} for rid, name in presets.items()}
    a, b = (get_preset(name).style for name in presets.values())
    differ = [k for k, v in a.to_dict().items() if b.to_dict()[k] != v]
    assert len(differ) > 4
    url = f"/api/v1/images/{image['id']}/style-map"
    for param in ("stroke_size", "jitter_position"):
        response = client.post(url, json={"segmentation_id": seg["id"], "styles": styles,
                                          "param": param, "max_size": max(shape)})
        assert response.status_code == 200, response.get_data(as_text=True)
        assert _png_array(response.data).shape == (height, width, 3)
        lo, hi = sorted((getattr(a, param), getattr(b, param)))
        assert float(response.headers["X-Range-Min"]) == pytest.approx(lo)
        assert float(response.headers["X-Range-Max"]) == pytest.approx(hi)
    job = start_painting(client, image["id"], seed=5, max_size=max(shape), lighting=False,
                         regions={"segmentation_id": seg["id"], "styles": styles})
    body = wait_for(client, job["id"])
    assert body["status"] == "done", body
    assert (body["width"], body["height"]) == (width, height)
    painting = _png_array(client.get(body["links"]["png"]).data)
    assert painting.shape == (height, width, 3)
    response = client.get(f"/api/v1/paintings/{job['id']}/style-map?param=jitter_position")
    assert response.status_code == 200, response.get_data(as_text=True)
    assert _png_array(response.data).shape == (height, width, 3)
    # Dabs only where the pointillist region seeds them (region 0, the right part).
    strokes = client.get(body["links"]["strokes"]).get_json()["strokes"]
    seeds_x = np.array([s["points"][0][0] for s in strokes])
    lengths = np.array([len(s["points"]) for s in strokes])
    assert (lengths[seeds_x > left + 8] == 1).all()
    assert lengths[seeds_x < left - 8].max() > 4


# ---------------------------------------------------------- field design
@pytest.mark.parametrize("shape", [(96, 128), (101, 151), (173, 111)], ids=shape_id)
def test_field_preview_finds_placed_singularities(client, shape):
    height, width = shape
    flat = upload_ok(client, png_bytes(np.full(shape + (3,), 128, np.uint8)))
    # At the same place relative to the photo on every canvas.
    wedge = (30 * width / 128, 40 * height / 96)
    tri = (95 * width / 128, 50 * height / 96)
    response = client.post(f"/api/v1/images/{flat['id']}/field-preview", json={
        "elements": [{"kind": "wedge", "x": wedge[0], "y": wedge[1], "radius": 20},
                     {"kind": "trisector", "x": tri[0], "y": tri[1], "radius": 20}],
        "zero_field_regions": [0], "max_size": 64})
    assert response.status_code == 200, response.get_data(as_text=True)
    body = response.get_json()
    small = _fit(shape, 64)
    assert (body["height"], body["width"]) == small
    assert body["preview_url"].startswith("data:image/png;base64,")
    png = base64.b64decode(body["preview_url"].split(",", 1)[1])
    assert _png_array(png).shape == small + (3,)
    points = body["singularities"]

    def near(kind, x, y):
        return any(p["kind"] == kind and math.hypot(p["x"] - x, p["y"] - y) < 5
                   for p in points)

    assert near("wedge", *wedge) and near("trisector", *tri), points
    url = f"/api/v1/images/{flat['id']}/field-preview"
    assert_json_error(client.post(url, json={"elements": [{"kind": "node", "x": 10,
                                                            "y": 200}]}),
                      422, "invalid_value", "elements[0].y")
    assert_json_error(client.post(url, json={"elements": [], "max_size": 4}), 422,
                      "invalid_value", "max_size")


def test_center_element_bends_the_strokes_around_it(client):
    yy, xx = np.mgrid[0:128, 0:128]
    flat = np.dstack([np.full((128, 128), 150), 110 + xx // 32, np.full((128, 128), 90)])
    image = upload_ok(client, png_bytes(flat))
    cx, cy, radius = 64.0, 64.0, 40.0
    job = start_painting(client, image["id"], preset="impressionist", seed=5, max_size=128,
                         lighting=False, zero_field_regions=[0],
                         style={"min_length": 6, "max_length": 16},
                         elements=[{"kind": "center", "x": cx, "y": cy, "radius": radius}])
    assert job["parameters"]["elements"][0]["kind"] == "center"
    assert job["parameters"]["zero_field_regions"] == [0]
    body = wait_for(client, job["id"])
    assert body["status"] == "done", body
    strokes = client.get(body["links"]["strokes"]).get_json()["strokes"]
    cosines = []
    for stroke in strokes:
        pts = np.asarray(stroke["points"], np.float64)
        if len(pts) < 2:
            continue
        seg = np.diff(pts, axis=0)
        mid = (pts[1:] + pts[:-1]) / 2 - (cx, cy)
        dist = np.hypot(mid[:, 0], mid[:, 1])
        length = np.hypot(seg[:, 0], seg[:, 1])
        use = (dist > 4) & (dist < radius) & (length > 1e-6)
        tangent = np.stack([-mid[:, 1], mid[:, 0]], axis=1) / np.maximum(dist, 1e-9)[:, None]
        cos = np.abs((seg * tangent).sum(axis=1)) / np.maximum(length, 1e-9)
        cosines.extend(cos[use].tolist())
    assert len(cosines) > 30, len(cosines)
    assert float(np.mean(cosines)) > 0.8, float(np.mean(cosines))


@pytest.mark.parametrize("shape", [(300, 451), (517, 333)])
def test_field_preview_and_painting_give_an_element_the_same_geometry(client, monkeypatch,
                                                                      shape):
    """Issue 9 part 3: the field preview scaled elements by separate x and y factors
    and the painting by one; on a non-square photo both must hand the field solver
    the same elements at the same size."""
    from painter import studio

    seen = []
    real = studio.design_field

    def spy(image, **kwargs):
        seen.append((image.shape[:2], [e.to_dict() for e in kwargs["elements"]],
                     tuple(kwargs["zero_field_regions"])))
        return real(image, **kwargs)

    monkeypatch.setattr(studio, "design_field", spy)
    height, width = shape
    yy, xx = np.mgrid[0:height, 0:width]
    photo = upload_ok(client, png_bytes(np.dstack([xx * 255 // width, yy * 255 // height,
                                                   np.full(shape, 90)])))
    elements = [{"kind": "wedge", "x": width * 0.3, "y": height * 0.6, "radius": width / 8},
                {"kind": "node", "x": width - 0.5, "y": height - 0.5, "radius": width / 16}]
    preview = client.post(f"/api/v1/images/{photo['id']}/field-preview", json={
        "elements": elements, "zero_field_regions": [0], "max_size": 64})
    assert preview.status_code == 200, preview.get_data(as_text=True)
    job = start_painting(client, photo["id"], preset="van-gogh", seed=1, max_size=64,
                         lighting=False, elements=elements, zero_field_regions=[0])
    assert wait_for(client, job["id"])["status"] == "done"
    assert len(seen) == 2, seen
    assert seen[0] == seen[1]
    body = preview.get_json()
    assert seen[0][0] == (body["height"], body["width"])
