"""``painterly serve``, ``painterly worker`` and ``painterly gc``.

``painterly serve [--host H] [--port P] [--instance DIR]``
    The web studio (waitress WSGI server) with an embedded Celery worker
    (threads pool, one thread per core) and the watchdog, all in one process.
    With no ``PAINTERLY_BROKER_URL`` the broker is the filesystem transport in
    the instance folder: nothing else needs to run.  On start it publishes
    again the jobs a previous run left queued, and warms the engine up in the
    background (:mod:`server.warmup`; ``GET /healthz`` says ``"engine":
    "warming"`` until its kernels are loaded).

``painterly worker [--instance DIR] [--concurrency N] [--loglevel L]``
    A real Celery prefork worker with a watchdog thread, for scaling out:
    point every web server and worker at the same ``PAINTERLY_DATABASE_URL``
    and ``PAINTERLY_BROKER_URL`` (e.g. ``redis://host:6379/0``).  Each pool
    process warms the engine up in the background as it starts.

``painterly gc [--instance DIR] [--retention-days N] [--dry-run]``
    Delete anonymous owners (no API token) inactive for longer than
    ``ANONYMOUS_RETENTION_DAYS`` with all they made, and blobs nothing
    references (:func:`server.storage.collect_garbage`); prints a JSON report.
    Run it daily (cron, a systemd timer).
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys

__all__ = ["main", "serve_command", "worker_command", "gc_command"]

log = logging.getLogger("painterly")


def _instance_path(value):
    return os.path.abspath(value or os.path.join(os.getcwd(), "instance"))


def _serve_parser():
    parser = argparse.ArgumentParser(prog="painterly serve",
                                     description="Run the web studio with an embedded worker.")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on "
                        "(default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=5000, help="port (default 5000)")
    parser.add_argument("--instance", metavar="DIR",
                        help="instance folder: database, queue, secret key "
                             "(default ./instance)")
    parser.add_argument("--concurrency", type=int, default=None,
                        help="embedded worker threads (default: number of cores)")
    parser.add_argument("--threads", type=int, default=8,
                        help="HTTP request threads (default 8)")
    parser.add_argument("--no-worker", action="store_true",
                        help="serve HTTP only; separate 'painterly worker' processes paint")
    parser.add_argument("--loglevel", default="INFO")
    return parser


def _worker_parser():
    parser = argparse.ArgumentParser(prog="painterly worker",
                                     description="Run a Celery prefork worker.")
    parser.add_argument("--instance", metavar="DIR",
                        help="instance folder (default ./instance)")
    parser.add_argument("--concurrency", type=int, default=None,
                        help="worker processes (default: number of cores)")
    parser.add_argument("--loglevel", default="INFO")
    parser.add_argument("--hostname", default=None, help="Celery node name")
    return parser


def _setup_logging(level):
    logging.basicConfig(level=getattr(logging, str(level).upper(), logging.INFO),
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt


def serve_command(argv):
    """Run ``painterly serve`` with the arguments after ``serve``; returns 0."""
    args = _serve_parser().parse_args(argv)
    _setup_logging(args.loglevel)
    from . import create_app
    from .celery_app import broker_url, is_filesystem_broker
    from .embedded import EmbeddedWorker, recover_jobs
    from .warmup import paint_thumbnails, start_warmup
    from .watchdog import Watchdog
    from .wsgi import make_server

    app = create_app(instance_path=_instance_path(args.instance))
    worker = watchdog = None
    # waitress refuses bodies over MAX_CONTENT_LENGTH itself, from the headers, in JSON.
    server = make_server(app, host=args.host, port=args.port, threads=args.threads)
    try:
        if not args.no_worker:
            if is_filesystem_broker(app):
                recover_jobs(app)
            worker = EmbeddedWorker(app, concurrency=args.concurrency).start()
        watchdog = Watchdog(app)
        watchdog.check_once()
        watchdog.start()
        start_warmup(app, painters=app.config["WARMUP_PAINTERS"],
                     after=lambda: paint_thumbnails(app))
        signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
        log.info("Painterly studio on http://%s:%s/ (instance %s, broker %s)",
                 args.host, server.effective_port, app.instance_path,
                 broker_url(app).split("@")[-1])
        server.run()            # returns on SIGINT/SIGTERM
    except KeyboardInterrupt:
        pass
    finally:
        log.info("shutting down")
        server.close()
        if watchdog is not None:
            watchdog.stop()
        if worker is not None:
            worker.stop()
    return 0


def worker_command(argv):
    """Run ``painterly worker`` with the arguments after ``worker``; returns its status."""
    args = _worker_parser().parse_args(argv)
    _setup_logging(args.loglevel)
    from celery import signals

    from . import create_app
    from .db import database
    from .watchdog import Watchdog

    app = create_app(instance_path=_instance_path(args.instance))
    celery = app.extensions["celery"]
    watchdogs = []

    def start_watchdog(sender=None, **kwargs):
        watchdogs.append(Watchdog(app).start())

    def stop_watchdog(sender=None, **kwargs):
        for watchdog in watchdogs:
            watchdog.stop()

    def fresh_pool(**kwargs):
        # A forked child must not share the parent's database connections.
        database(app).dispose(close=False)

    def warm_pool_process(**kwargs):
        # Each pool process loads (or, on a fresh install, compiles) the kernels
        # in the background as soon as it exists, not on its first job.
        from .warmup import start_warmup

        start_warmup(painters=app.config["WARMUP_PAINTERS"])

    signals.worker_ready.connect(start_watchdog, weak=False)
    signals.worker_shutdown.connect(stop_watchdog, weak=False)
    signals.worker_process_init.connect(fresh_pool, weak=False)
    signals.worker_process_init.connect(warm_pool_process, weak=False)
    database(app).dispose()
    concurrency = args.concurrency or os.cpu_count() or 1
    celery_argv = ["worker", "--pool=prefork", f"--concurrency={concurrency}",
                   f"--loglevel={args.loglevel}", f"--queues={app.config['QUEUE_NAME']}",
                   "--without-gossip", "--without-mingle"]
    if args.hostname:
        celery_argv.append(f"--hostname={args.hostname}")
    try:
        celery.worker_main(celery_argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def _gc_parser():
    parser = argparse.ArgumentParser(
        prog="painterly gc", description="Delete expired anonymous owners' data and "
                                         "unreferenced blobs.")
    parser.add_argument("--instance", metavar="DIR", help="instance folder (default ./instance)")
    parser.add_argument("--retention-days", type=float, default=None,
                        help="inactivity after which an owner without an API token is "
                             "deleted (default: ANONYMOUS_RETENTION_DAYS, 30)")
    parser.add_argument("--dry-run", action="store_true", help="report, delete nothing")
    return parser


def gc_command(argv):
    """Run ``painterly gc``; prints the report as JSON, returns 0 (2 for bad arguments)."""
    import json

    args = _gc_parser().parse_args(argv)
    if args.retention_days is not None and not args.retention_days > 0:
        print("painterly gc: --retention-days must be positive", file=sys.stderr)
        return 2
    _setup_logging("WARNING")
    from . import create_app
    from .db import get_db
    from .storage import collect_garbage

    app = create_app(instance_path=_instance_path(args.instance))
    days = (args.retention_days if args.retention_days is not None
            else app.config["ANONYMOUS_RETENTION_DAYS"])
    with app.app_context():
        report = collect_garbage(get_db(), retention_days=days, dry_run=args.dry_run)
    print(json.dumps({**report, "owners": len(report["owners"]), "retention_days": days}))
    return 0


def main(argv=None):
    """Dispatch ``serve ...``, ``worker ...`` or ``gc ...``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    commands = {"serve": serve_command, "worker": worker_command, "gc": gc_command}
    if not argv or argv[0] not in commands:
        print("usage: painterly {serve,worker,gc} [options]  (see --help of each)",
              file=sys.stderr)
        return 2
    return commands[argv[0]](argv[1:])


if __name__ == "__main__":
    sys.exit(main())
