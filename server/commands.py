"""The ``painterly`` console script: engine commands and server commands.

``paint`` and ``presets`` belong to the engine (:mod:`painter.cli`); ``serve``
and ``worker`` start the web studio and Celery workers (:mod:`server.cli`).
This dispatcher lives in ``server`` because ``painter`` never imports it.
"""

import sys

__all__ = ["main"]

_SERVER_COMMANDS = {"serve", "worker", "gc"}


def main(argv=None):
    """Entry point of the ``painterly`` script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in _SERVER_COMMANDS:
        from . import cli

        return cli.main(argv)
    from painter import cli as painter_cli

    if not argv or argv[0] in ("-h", "--help"):
        painter_cli.build_parser().print_help()
        print("\nserver commands:\n  serve [--host H] [--port P] [--instance DIR]\n"
              "  worker  (a Celery worker; needs PAINTERLY_BROKER_URL)\n"
              "  gc [--instance DIR] [--retention-days N] [--dry-run]")
        return 0 if argv else 2
    return painter_cli.main(argv)


if __name__ == "__main__":
    sys.exit(main())
