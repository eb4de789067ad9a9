"""The Evolve grid's speed as a user sees it: Chromium (Playwright) on the real studio (issue 15).

The real app (``create_app`` + the embedded Celery worker with its default threads, SQLite and the
filesystem broker) serves on a free local port; Debian's Chromium opens the studio, uploads the photo,
and for each space of ``--spaces`` starts an evolution, waits for its grid, then ``--generations``
times clicks a candidate's rating bar and measures, from the click, the seconds until the first
candidate image of the next generation is loaded in the page and until all nine are (the grid shows
each candidate as it finishes).  Each candidate's own render time (``render_seconds`` of the API) is
printed too, with the load average before and after: on a shared machine the absolute numbers move
with the load, the split between render time and the rest (queue, polling, transfer) much less.

Run: ``.venv/bin/python bench/bench_evolve_browser.py [--spaces segmentation,layered:van-gogh,
layered:impressionist] [--generations 3] [--image coffee] [--quick]`` (needs /usr/bin/chromium;
says so and exits 0 without it).
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]

_LOADED = """gen => {
  const root = document.querySelector('#evolve');
  if (root.dataset.generation !== String(gen)) return -1;
  return [...document.querySelectorAll('.evolve-cell')].filter((c) => {
    const img = c.querySelector('.evolve-image');
    return c.dataset.status === 'done' && img && img.complete && img.naturalWidth > 0;
  }).length;
}"""


def _wait_loaded(page, generation, count, timeout):
    page.wait_for_function(f"() => ({_LOADED})({generation}) >= {count}", timeout=timeout * 1000,
                           polling=10)


def _photo(name, folder):
    from PIL import Image
    from skimage import data

    path = Path(folder) / f"{name}.png"
    Image.fromarray(np.asarray(getattr(data, name)())[..., :3]).save(path)
    return path


def run(args):
    from playwright.sync_api import sync_playwright
    from werkzeug.serving import make_server

    logging.getLogger("werkzeug").setLevel(logging.WARNING)     # no line per request
    from server import create_app
    from server.db import database
    from server.embedded import EmbeddedWorker

    with tempfile.TemporaryDirectory() as instance:
        app = create_app({"SECRET_KEY": "bench", "BROKER_POLLING_INTERVAL": 0.02},
                         instance_path=instance)
        app.test_client().get("/api/v1/presets/van-gogh/thumbnail.png")      # JIT warm-up
        worker = EmbeddedWorker(app).start()
        httpd = make_server("127.0.0.1", 0, app, threaded=True)
        thread = threading.Thread(target=httpd.serve_forever, daemon=True)
        thread.start()
        photo = _photo(args.image, instance)
        base = f"http://127.0.0.1:{httpd.server_port}"
        print(f"Chromium on the studio, {args.image}, previews at "
              f"{app.config['EVOLVE_PREVIEW_SIZE']} px, {worker.concurrency} worker threads; "
              f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        try:
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                page = browser.new_page(viewport={"width": 1440, "height": 900})
                page.goto(base + "/")
                page.set_input_files("#file-input", str(photo))
                page.wait_for_selector("#stage[data-photo=loaded]", timeout=120_000)
                page.locator("#evolve-toggle").click()
                for space in args.spaces.split(","):
                    _bench_space(page, base, space, args)
                browser.close()
        finally:
            httpd.shutdown()
            worker.stop(timeout=60)
            database(app).dispose()
        print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def _bench_space(page, base, space, args):
    painter, _, preset = space.partition(":")
    options = page.locator("#evolve-space option").evaluate_all(
        "os => os.map((o) => o.value)")
    value = next((o for o in options if o in (space, preset, f"{painter}/{preset}")), None)
    if value is None:
        print(f"  {space}: not offered by the studio ({', '.join(options)})")
        return
    page.select_option("#evolve-space", value)
    page.fill("#evolve-seed", str(args.seed))
    t0 = time.perf_counter()
    page.get_by_role("button", name="Start", exact=True).click()
    _wait_loaded(page, 0, 9, args.timeout)
    created = time.perf_counter() - t0
    firsts, alls, renders = [], [], []
    for g in range(args.generations):
        bar = page.locator(".evolve-bar").nth(g % 9)
        bar.scroll_into_view_if_needed()
        box = bar.bounding_box()
        t0 = time.perf_counter()
        page.mouse.click(box["x"] + 0.8 * box["width"], box["y"] + box["height"] / 2)
        _wait_loaded(page, g + 1, 1, args.timeout)
        firsts.append(time.perf_counter() - t0)
        _wait_loaded(page, g + 1, 9, args.timeout)
        alls.append(time.perf_counter() - t0)
        evo_id = page.evaluate("() => JSON.parse(localStorage.getItem('painterly.evolution') "
                               "|| 'null')?.id")
        if evo_id:
            body = page.request.get(f"{base}/api/v1/evolutions/{evo_id}").json()
            renders += [c["render_seconds"] for c in body["candidates"] if c.get("render_seconds")]
    shown = page.locator(".evolve-image").first.evaluate(
        "i => [i.naturalWidth, i.naturalHeight, Math.round(i.getBoundingClientRect().width), "
        "Math.round(i.getBoundingClientRect().height)]")
    one = f"; one render median {statistics.median(renders):.2f} s" if renders else ""
    print(f"  {space:24s} start -> grid {created:6.2f} s; rating -> first candidate shown "
          f"{statistics.median(firsts):5.2f} s, all nine {statistics.median(alls):5.2f} s "
          f"(max {max(alls):.2f}){one}; painted {shown[0]} x {shown[1]} px, shown "
          f"{shown[2]} x {shown[3]} CSS px; load {os.getloadavg()[0]:.2f}", flush=True)
    page.get_by_role("button", name="Undo last rating").wait_for()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spaces", default="segmentation,layered:van-gogh,layered:impressionist")
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--image", default="coffee")
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=300.0)
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: the segmentation space, one rating")
    args = parser.parse_args(argv)
    if args.quick:
        args.spaces, args.generations = "segmentation", 1
    if not os.access(CHROMIUM, os.X_OK):
        print(f"skipped: needs Debian's Chromium at {CHROMIUM}")
        return 0
    run(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
