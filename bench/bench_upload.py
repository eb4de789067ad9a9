"""Benchmark of a large photo upload on loopback: a 15 Mpx JPEG of about 1 MB.

Measures, side by side in one run:

1. In process: the old upload path (``normalize_upload``: decode + full-size
   PNG re-encode) against the new one (``check_upload``: the same guarded
   decode + a 512 px thumbnail), and the bytes each leaves to send back.
2. Over HTTP on 127.0.0.1 (the real app, werkzeug, one thread per request):
   ``POST /api/v1/images`` then ``GET display_url``, the time until the studio
   has the bytes it shows, and their size.
3. With ``--browser``: the studio in Debian's Chromium (Playwright), from
   choosing the file to the photo drawn on the stage (``data-photo=loaded``).

Usage::

    python bench/bench_upload.py [--runs 3] [--browser] [--quick]
"""

from __future__ import annotations

import argparse
import http.cookiejar
import io
import os
import statistics
import sys
import tempfile
import threading
import time
import urllib.request
import uuid
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))


def photo_jpeg(width=4740, height=3160, target=1_000_000):
    """grace_hopper enlarged to 15 Mpx, saved as a JPEG near ``target`` bytes."""
    import numpy as np
    from PIL import Image

    rng = np.random.default_rng(0)
    base = Image.open(REPO / "tests" / "data" / "grace_hopper.jpg").convert("RGB")
    big = np.asarray(base.resize((width, height), Image.BICUBIC)).astype(np.int16)
    big = np.clip(big + rng.normal(0, 3, big.shape), 0, 255).astype(np.uint8)  # sensor grain
    best = None
    for quality in (30, 40, 50, 60, 70, 80):
        buffer = io.BytesIO()
        Image.fromarray(big).save(buffer, format="JPEG", quality=quality)
        data = buffer.getvalue()
        if best is None or abs(len(data) - target) < abs(len(best) - target):
            best = data
    return best


def multipart(data, filename):
    boundary = uuid.uuid4().hex
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; "
            f"filename=\"{filename}\"\r\nContent-Type: image/jpeg\r\n\r\n").encode() + data + \
        f"\r\n--{boundary}--\r\n".encode()
    return body, f"multipart/form-data; boundary={boundary}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: one run of a 1.5 Mpx JPEG, no browser")
    parser.add_argument("--browser", action="store_true",
                        help="also time the studio in /usr/bin/chromium")
    args = parser.parse_args(argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    import json
    import logging

    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    from werkzeug.serving import make_server

    from painter.imageio import check_upload, normalize_upload
    from server import create_app

    print(f"load average: {os.getloadavg()}")
    size = (1500, 1000) if args.quick else (4740, 3160)
    if args.quick:
        args.runs, args.browser = 1, False
    jpeg = photo_jpeg(*size, target=100_000 if args.quick else 1_000_000)
    print(f"photo: {size[0]} x {size[1]} JPEG, {len(jpeg) / 1e6:.2f} MB")
    old, new = [], []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        png, _, _ = normalize_upload(jpeg)
        old.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        checked = check_upload(jpeg)
        new.append(time.perf_counter() - t0)
    print(f"in process  normalize_upload (old): {statistics.median(old):.2f} s, "
          f"sends back {len(png) / 1e6:.1f} MB PNG")
    print(f"in process  check_upload (new):     {statistics.median(new):.2f} s, "
          f"thumbnail {len(checked.thumbnail) / 1e3:.0f} kB; "
          f"ratio {statistics.median(old) / statistics.median(new):.1f}x")

    with tempfile.TemporaryDirectory() as instance:
        app = create_app(test_config={"SECRET_KEY": "bench", "MAX_CONTENT_LENGTH": 64 << 20},
                         instance_path=instance)
        httpd = make_server("127.0.0.1", 0, app, threaded=True)
        thread = threading.Thread(target=httpd.serve_forever, daemon=True)
        thread.start()
        base = f"http://127.0.0.1:{httpd.server_port}"
        opener = urllib.request.build_opener(
            urllib.request.HTTPCookieProcessor(http.cookiejar.CookieJar()))
        posts, totals = [], []
        try:
            for _ in range(args.runs):
                body, ctype = multipart(jpeg, "big.jpg")
                request = urllib.request.Request(f"{base}/api/v1/images", data=body,
                                                 method="POST",
                                                 headers={"Content-Type": ctype,
                                                          "Origin": base,
                                                          "Sec-Fetch-Site": "same-origin"})
                t0 = time.perf_counter()
                with opener.open(request) as answer:
                    image = json.loads(answer.read())
                t1 = time.perf_counter()
                with opener.open(base + image["display_url"]) as answer:
                    shown = answer.read()
                t2 = time.perf_counter()
                posts.append(t1 - t0)
                totals.append(t2 - t0)
            if args.browser:
                studio = browser_times(base, jpeg, args.runs)
        finally:
            httpd.shutdown()
    print(f"loopback    POST /images: {statistics.median(posts):.2f} s; until the display "
          f"bytes are in ({len(shown) / 1e6:.2f} MB, the original): "
          f"{statistics.median(totals):.2f} s (median of {args.runs})")
    if args.browser:
        print(f"Chromium    file chosen -> photo on the stage: {statistics.median(studio):.2f} s "
              f"(median of {args.runs})")
    print(f"load average: {os.getloadavg()}")


def browser_times(base, jpeg, runs):
    """Seconds from choosing the file to the photo drawn, in the studio."""
    from playwright.sync_api import sync_playwright

    times = []
    with tempfile.TemporaryDirectory() as folder, sync_playwright() as p:
        path = Path(folder) / "big.jpg"
        path.write_bytes(jpeg)
        browser = p.chromium.launch(executable_path="/usr/bin/chromium")
        try:
            for _ in range(runs):
                page = browser.new_page(viewport={"width": 1400, "height": 900})
                page.goto(base + "/")
                page.wait_for_selector("#app[data-ready=true]", state="attached", timeout=120_000)
                # Preset thumbnails are painted on a fresh server's first visit: not part of an upload.
                page.wait_for_load_state("networkidle", timeout=300_000)
                t0 = time.perf_counter()
                page.set_input_files("#file-input", str(path))
                page.wait_for_selector("#stage[data-photo=loaded]", timeout=120_000)
                times.append(time.perf_counter() - t0)
                page.close()
        finally:
            browser.close()
    return times


if __name__ == "__main__":
    main()
