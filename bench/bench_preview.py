"""The studio's instant preview (issue 16 item 2): server time per preview per preset, and the time from a
change to the preview on screen in Chromium.

1. **Server** (in process, ``create_app`` + Flask's test client, no worker: previews paint on the request
   thread): for every preset of the layered painter, and every other painter's default parameters, the
   seconds of ``POST /api/v1/previews`` at ``--size`` px (default 320, the studio's) for a painting of
   ``--max-size`` px, on grace_hopper and on scikit-image's coffee enlarged to ``--photo`` px; the median of
   ``--runs`` warm runs (a first, untimed run compiles and fills the per-process photo cache), each with a
   new seed so nothing is cached.  The engine's own share (``timings``) is not reported here: this is what
   a user waits for, decode, paint and PNG encoding included.
2. **Browser** (``--browser``): the real app on a local port with its embedded worker, Debian's Chromium
   through Playwright; after the photo's first preview, ``--changes`` changes of the stroke size typed into
   its number box; for each, the milliseconds from the change to the preview drawn (``data-preview-ms`` of
   the stage: the 200 ms debounce, the request, the PNG's decode), median and worst.

The load average is printed before and after; the numbers of a shared machine are noisy, compare runs
made side by side.

Run: ``.venv/bin/python bench/bench_preview.py [--size 320] [--runs 3] [--browser]`` (``--quick``: a
smoke run at small sizes, as ``make bench BENCH_ARGS=--quick`` and the tests do).
"""

from __future__ import annotations

import argparse
import io
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
GRACE = ROOT / "tests" / "data" / "grace_hopper.jpg"


def _png(array):
    buffer = io.BytesIO()
    Image.fromarray(array).save(buffer, format="PNG")
    return buffer.getvalue()


def _photos(long_side):
    from skimage import data

    coffee = Image.fromarray(data.coffee())
    scale = long_side / max(coffee.size)
    coffee = coffee.resize((round(coffee.size[0] * scale), round(coffee.size[1] * scale)), Image.LANCZOS)
    return {"grace_hopper": GRACE.read_bytes(), f"coffee@{long_side}": _png(np.asarray(coffee))}


def _app():
    from server import create_app

    return create_app({"TESTING": True, "SECRET_KEY": "bench", "PREVIEW_TIME_LIMIT": 120,
                       "PREVIEW_WAIT": 120}, instance_path=tempfile.mkdtemp(prefix="bench-preview-"))


def _cases(quick=False):
    from painter.painters.registry import available_painters

    if quick:                       # one preset of the layered painter, one other painter
        yield "layered", "impressionist"
        yield "segmentation", None
        return
    for name, spec in available_painters().items():
        if spec.presets and name == "layered":
            for preset in spec.presets:
                yield name, preset
        else:
            yield name, None


def bench_server(args):
    app = _app()
    client = app.test_client()
    images = {}
    for label, data in _photos(args.photo).items():
        answer = client.post("/api/v1/images", data={"file": (io.BytesIO(data), f"{label}.png")},
                             content_type="multipart/form-data")
        assert answer.status_code == 201, answer.get_data(as_text=True)
        images[label] = answer.get_json()
    print(f"server: POST /api/v1/previews at {args.size} px for a painting of {args.max_size} px, median of "
          f"{args.runs} warm runs; load average {os.getloadavg()[0]:.2f}")
    print(f"{'painter':<14} {'preset':<30} " + " ".join(f"{label:>16}" for label in images))
    for painter, preset in _cases(args.quick):
        row = []
        for image in images.values():
            body = {"image_id": image["id"], "painter": painter, "max_size": args.max_size,
                    "size": args.size, "session": "bench"}
            if preset:
                body["preset"] = preset
            first = client.post("/api/v1/previews", json={**body, "seed": 0})
            if first.status_code != 200:
                row.append(f"{first.get_json()['error']['code']:>16}")
                continue
            times = []
            for run in range(args.runs):
                started = time.perf_counter()
                answer = client.post("/api/v1/previews", json={**body, "seed": run + 1})
                times.append(time.perf_counter() - started)
                assert answer.status_code == 200, answer.get_data(as_text=True)
            size = Image.open(io.BytesIO(answer.data)).size
            row.append(f"{statistics.median(times):>8.3f} s {size[0]}x{size[1]:<3}")
        print(f"{painter:<14} {preset or '(defaults)':<30} " + " ".join(row))
    print(f"load average after: {os.getloadavg()[0]:.2f}")


def bench_browser(args):
    from playwright.sync_api import expect, sync_playwright

    expect.set_options(timeout=120_000)
    from werkzeug.serving import make_server

    from server.embedded import EmbeddedWorker

    app = _app()
    worker = EmbeddedWorker(app, concurrency=1).start()
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    photo = Path(tempfile.mkdtemp()) / "coffee.png"
    photo.write_bytes(_photos(args.photo)[f"coffee@{args.photo}"])
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path="/usr/bin/chromium",
                                         args=["--no-sandbox", "--disable-gpu"])
            page = browser.new_page(base_url=f"http://127.0.0.1:{httpd.server_port}",
                                    viewport={"width": 1400, "height": 900})
            page.set_default_timeout(120_000)
            page.goto("/")
            expect(page.locator(".preset").first).to_be_visible()
            page.set_input_files("#file-input", photo)
            stage = page.locator("#stage")
            expect(stage).to_have_attribute("data-preview", "shown")
            shown = []
            for i in range(args.changes):
                size = (6, 10, 20, 28, 36, 44, 52, 60)[i % 8]
                page.get_by_label("Stroke size, exact value").fill(str(size))
                expect(stage).to_have_attribute("data-preview-for", f'{{"stroke_size":{size}}}')
                shown.append(int(stage.get_attribute("data-preview-ms")))
                page.wait_for_timeout(300)
            browser.close()
    finally:
        httpd.shutdown()
        worker.stop(timeout=10)
    print(f"browser: change -> preview shown in Chromium ({args.changes} stroke-size changes on coffee at "
          f"{args.photo} px): median {statistics.median(shown)} ms, worst {max(shown)} ms "
          f"(all: {shown}); load average {os.getloadavg()[0]:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=320)
    parser.add_argument("--max-size", type=int, default=1024)
    parser.add_argument("--photo", type=int, default=1024, help="long side of the enlarged coffee photo")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--browser", action="store_true")
    parser.add_argument("--changes", type=int, default=6)
    parser.add_argument("--no-server", action="store_true")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: small sizes, one run, two painters, no browser")
    args = parser.parse_args()
    if args.quick:
        args.size, args.max_size, args.photo, args.runs, args.browser = 96, 192, 160, 1, False
    if not args.no_server:
        bench_server(args)
    if args.browser:
        bench_browser(args)


if __name__ == "__main__":
    main()
