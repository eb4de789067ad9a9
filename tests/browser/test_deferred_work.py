"""The studio's API client follows deferred work (issue 18): a segmentation and a field
preview of an image over ``SYNC_MAX_PIXELS`` (1 Mpx) are answered 202 with a work
resource, and ``api.request`` polls it until it resolves to what a small image's request
answers."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image


def _large_png():
    """1100 x 1000 (1.1 Mpx): smooth colours with a few squares, a fast PNG."""
    yy, xx = np.mgrid[0:1000, 0:1100]
    rgb = np.stack([xx * 255 // 1100, yy * 255 // 1000, (xx + yy) * 255 // 2100], -1)
    rgb[200:500, 300:700] = (230, 40, 40)
    buffer = io.BytesIO()
    Image.fromarray(rgb.astype(np.uint8)).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()


SCRIPT = """
async ([png]) => {
  const { createApi, ApiError } = await import('/static/js/api.js');
  const api = createApi('/api/v1');
  const bytes = Uint8Array.from(atob(png), (c) => c.charCodeAt(0));
  const image = await api.uploadImage(new File([bytes], 'large.png', { type: 'image/png' }));
  const path = `/images/${image.id}`;
  const raw = await fetch(`/api/v1${path}/segmentations`, { method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ method: 'slic', granularity: 0.2 }) });
  const deferred = { status: raw.status, body: await raw.json() };
  const seg = (await api.request('POST', `${path}/segmentations`,
    { json: { method: 'slic', granularity: 0.2 } })).body;
  const preview = (await api.request('POST', `${path}/field-preview`,
    { json: { elements: [{ kind: 'center', x: 500, y: 400 }], max_size: 128 } })).body;
  return { deferred, seg, preview };
}
"""


def test_the_api_client_polls_deferred_work_to_its_result(page):
    import base64

    page.goto("/")
    out = page.evaluate(SCRIPT, [base64.b64encode(_large_png()).decode()])
    assert out["deferred"]["status"] == 202 and out["deferred"]["body"]["status"] == "queued"
    assert out["deferred"]["body"]["work_url"].startswith("/api/v1/work/")
    seg = out["seg"]
    assert seg["method"] == "slic" and len(seg["regions"]) > 1 and seg["width"] == 1100
    preview = out["preview"]
    assert preview["preview_url"].startswith("data:image/png;base64,")
    assert max(preview["width"], preview["height"]) == 128
