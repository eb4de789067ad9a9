"""The ``painterly`` console script: engine commands and server commands.

``paint`` and ``presets`` belong to the engine (:mod:`painter.cli`); ``serve``
and ``worker`` start the web studio and Celery workers (:mod:`server.cli`).
This dispatcher lives in ``server`` because ``painter`` never imports it.
"""

import os
import sys

# The engine's parallelism is numba's: its kernels use every core. The linear
# algebra it calls is small (a 243 x 243 eigenproblem in the salience measure,
# Gaussian-process fits of the interactive search), and OpenBLAS's own threads
# contending with numba's made those 5-100 times slower on a busy machine
# (0.86 s instead of 6 ms for one eigh). Set before numpy is first imported; a
# value the user exported wins.
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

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
