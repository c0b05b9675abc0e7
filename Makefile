# The two entry points of the README: `make book` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
export TQDM_DISABLE ?= 1
# matplotlib's font cache inside this checkout's venv: a cache shared with another
# checkout names that one's font files, and once they are gone the figures' fonts fall back.
export MPLCONFIGDIR ?= $(abspath $(VENV))/matplotlib

.PHONY: book pdf archive test unit lint typecheck mutation hooks browser cluster benchmarks clean

$(VENV)/.installed: requirements.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# The optional extras, each pinned in its own file: Ray for
# `regenerate --executor ray` (the tests run its tests), Stable-Baselines3 for benchmarks/.
$(VENV)/.cluster: requirements-cluster.txt $(VENV)/.installed
	$(PY) -m pip install --quiet -r requirements-cluster.txt
	touch $@
cluster: $(VENV)/.cluster

# pre-commit, for `make hooks`: the lint and the type check before every commit.
$(VENV)/.dev: requirements-dev.txt $(VENV)/.installed
	$(PY) -m pip install --quiet --no-deps -r requirements-dev.txt
	touch $@
hooks: $(VENV)/.dev
	$(VENV)/bin/pre-commit install

$(VENV)/.benchmarks: benchmarks/requirements.txt $(VENV)/.installed
	$(PY) -m pip install --quiet -r benchmarks/requirements.txt
	touch $@
benchmarks: $(VENV)/.benchmarks

# Regenerate missing results at each chapter's default profile, execute the
# notebooks, build the HTML with warnings as errors, then print the whole book as one
# PDF (headless Chromium) into the built HTML, where every page links it.
book: $(VENV)/.installed browser
	$(PY) -m devrl regenerate
	$(VENV)/bin/jupyter-book build . -W -n --keep-going
	$(PY) -m devrl.book.pdf --ship

# The whole book as one PDF (_build/pdf/devrl.pdf), printed offline by the headless
# Chromium the tests use, from the executed notebooks (nothing is computed).
pdf: $(VENV)/.installed browser
	$(PY) -m devrl.book.pdf

# A self-contained, verifiable copy of the book (_build/archive/devrl-<commit>.tar.gz:
# committed files, built HTML and PDF, a SHA-256 manifest), from a clean commit;
# `python -m devrl verify ARCHIVE` checks it.
archive: pdf
	$(VENV)/bin/jupyter-book build . -W -n --keep-going
	$(PY) -m devrl.book.archive

# Headless Chromium for the test that loads the built pages.
browser:
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver; }

lint: $(VENV)/.installed
	$(PY) -m ruff check devrl tests scripts benchmarks

# mypy on devrl/, as configured in pyproject.toml.
typecheck: $(VENV)/.installed
	$(PY) -m mypy

# The fast tests: all but those marked slow (the built book and its browser, worker
# pools and Ray, coverage simulations, fingerprints); under 3 minutes on two cores.
unit: $(VENV)/.installed
	$(PY) -m pytest -n auto --dist loadfile -m "not slow"

# Lint, type check, then pytest on a worker per core, a test file to each: a file's
# fixtures (a chapter at smoke, the built book, a Ray cluster) are made once, in one worker.
test: $(VENV)/.installed $(VENV)/.cluster browser lint typecheck
	$(PY) -m pytest -n auto --dist loadfile

# Does every fingerprint catch the mutants of scripts/mutation_test.py? Its table, with the
# machine and commit it ran on, is committed in benchmarks/mutation.md (≈ 10 min, one core).
mutation: $(VENV)/.installed
	$(PY) scripts/mutation_test.py --out benchmarks/mutation.md

clean:
	rm -rf _build
