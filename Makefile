# Painterly: `make serve` starts the studio, `make test` runs every test.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: serve test bench install browser clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# After installing, compile the engine's numba kernels once (every painter paints a
# small synthetic photo; cached next to the sources), so that the first painting
# after `make serve` does not wait on compilation. A failure here only means the
# kernels compile on first use.
$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[test]'
	@echo "Compiling the engine's kernels (once; cached next to the sources)"
	@OPENBLAS_NUM_THREADS=1 $(PY) -c 'from painter.painters.warmup import warm_up; warm_up()' \
	  || echo "kernel warm-up failed: they will compile on first use"
	touch $(STAMP)

install: $(STAMP)

# Debian's Chromium for the real-browser tests (never `playwright install`).
browser:
	@if [ ! -x /usr/bin/chromium ]; then \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  echo "Installing Debian's chromium for the browser tests"; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium \
	    || echo "chromium could not be installed: browser tests will be skipped"; \
	fi

serve: $(STAMP)
	$(VENV)/bin/painterly serve

test: $(STAMP) browser
	$(PY) -m pytest -q

# Every bench/*.py script, in name order; `make bench BENCH_ARGS=--quick` is a
# fast smoke run of them all at small sizes.
BENCH_ARGS ?=
# One OpenBLAS thread, as the `painterly` command sets (server/commands.py).
bench: $(STAMP)
	@set -e; export OPENBLAS_NUM_THREADS=$${OPENBLAS_NUM_THREADS:-1}; for script in bench/*.py; do \
	  echo "== $$script $(BENCH_ARGS)"; $(PY) $$script $(BENCH_ARGS); \
	done

clean:
	rm -rf $(VENV) instance .pytest_cache
