# numphot -- the two commands a newcomer needs are `make lab` and `make test`.
# Everything installs into .venv beside this file; nothing is needed beforehand
# but Python >= 3.10 and make.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PYTEST_ARGS ?= -n auto --dist loadfile
LAB_ARGS ?=
APP_PORT ?= 8866
# A browser test that ran out of time may be a slow machine: it runs once more. Any
# other failure (a wrong number, an element that is not on the page) fails at once.
E2E_ARGS ?= --reruns 1 --only-rerun '^E2ETimeout: '
# What make e2e runs (a file or a -k expression narrows it: make e2e E2E_TESTS=tests_e2e/test_book.py).
E2E_TESTS ?= tests_e2e
# Runs of the widget benchmark (the median is kept).
BENCH_WIDGETS_RUNS ?= 3

# The course solves many tiny systems (5 unknowns, 6 to 50 observations); a
# multi-threaded BLAS only adds start-up and contention to those (20x slower
# per adjustment on a busy two-core machine), so one thread each.
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

.PHONY: install-all lab my lint test exercises check-exercises clean-notebooks clean help app e2e bench bench-widgets versions book book-offline

help:
	@echo "Targets (each installs what it needs into .venv on first use):"
	@echo "  make lab              open the course in JupyterLab (the repository as root, chapter 00 open)"
	@echo "  make my N=01          copy exercise 01 to work/ (your own file; never overwrites a copy)"
	@echo "  make lint             ruff (pyflakes, bugbear, pyupgrade) on lib, tools, tests, benchmarks"
	@echo "  make test             lint, check exercises/ is current, run the library tests, execute every notebook"
	@echo "  make exercises        regenerate exercises/ from solutions/"
	@echo "  make check-exercises  fail if a committed exercise is not what solutions/ generates"
	@echo "  make clean-notebooks  strip outputs and widget state from all notebooks"
	@echo "  make app              the classroom page (Q_vv explorer + blunder widget) with Voila"
	@echo "  make e2e              browser tests of the widgets (needs Chromium); writes no tracked file"
	@echo "  make book             the web edition: every chapter with its outputs, in build/book/html"
	@echo "  make book-offline     the same, built in a network namespace with loopback only (proves it needs no network)"
	@echo "  make bench            compare numphot with OpenCV, pycolmap, statsmodels, and bench-widgets; writes benchmarks/RESULTS.md"
	@echo "  make bench-widgets    how fast the widgets follow the mouse in Chromium; writes widget.* of benchmarks/results.json"
	@echo "  make versions         print the versions of the key packages and of Chromium"
	@echo "  make install-all      install what test, e2e and book need in one step (what CI does)"
	@echo "  make clean            remove .venv, the test caches and the executed notebooks"
	@echo ""
	@echo "Variables (make VAR=value target):"
	@echo "  PYTHON=$(PYTHON)          interpreter that creates .venv (Python >= 3.10)"
	@echo "  N=                       exercise number for make my, e.g. N=01"
	@echo "  LAB_ARGS=$(LAB_ARGS)               extra JupyterLab options, e.g. LAB_ARGS=--allow-root or \"--no-browser --port 8890\""
	@echo "  APP_PORT=$(APP_PORT)           port of make app (on 127.0.0.1)"
	@echo "  PYTEST_ARGS=$(PYTEST_ARGS)  options of make test's pytest"
	@echo "  E2E_ARGS=$(E2E_ARGS)  options of make e2e's pytest"
	@echo "  E2E_TESTS=$(E2E_TESTS)   what make e2e runs"
	@echo "  BENCH_WIDGETS_RUNS=$(BENCH_WIDGETS_RUNS)   runs of make bench-widgets (the median is kept)"
	@echo "  BOOK_BUILD=$(BOOK_BUILD)     where make book writes the site (the executed notebooks: build/executed)"

$(BIN)/python:
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else "numphot needs Python >= 3.10; this is " + sys.version.split()[0] + ". Run: make PYTHON=python3.12 ...")'
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	@touch $(STAMP)

# Rooted at the repository, so that notebooks/, exercises/, solutions/ and work/ are all in
# the file browser; chapter 00 opens in the first tab.
LAB_CMD = $(BIN)/jupyter lab --ServerApp.root_dir="$(CURDIR)" $(LAB_ARGS) notebooks/00-introduction.ipynb

lab: $(STAMP)
	$(LAB_CMD)

# Your own copy of an exercise in work/ (git-ignored; an existing copy is never overwritten).
my:
	@test -n "$(N)" || { echo "make my needs the exercise number, e.g. make my N=01" >&2; exit 2; }
	$(PYTHON) tools/copy_exercise.py $(N)

lint: $(STAMP)
	$(BIN)/ruff check lib tools tests benchmarks

test: lint
	$(BIN)/python tools/make_exercises.py --check
	$(BIN)/python -m pytest $(PYTEST_ARGS)

exercises: $(STAMP)
	$(BIN)/python tools/make_exercises.py

check-exercises: $(STAMP)
	$(BIN)/python tools/make_exercises.py --check

clean-notebooks: $(STAMP)
	$(BIN)/python tools/clean_notebooks.py notebooks solutions exercises

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis build/executed

APP_STAMP := $(VENV)/.installed-app
E2E_STAMP := $(VENV)/.installed-e2e

$(APP_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,app]"
	@touch $@

$(E2E_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,e2e]"
	@touch $@

# How the classroom app is served; the browser tests serve it with the same options (read from here).
# Voila 0.5 takes only `resources` from a template's conf.json (its other settings are read before the
# template is known), so the pre-heated kernel is asked for here.
APP_ARGS := --theme=light --template=classroom --VoilaConfiguration.preheat_kernel=True

app: $(APP_STAMP)
	JUPYTER_PATH=$(CURDIR)/app/share $(BIN)/voila app/classroom.ipynb --Voila.ip=127.0.0.1 --port=$(APP_PORT) --no-browser $(APP_ARGS)

# Screenshots, server logs and the widget figures measured on the way go to E2E_ARTIFACTS
# (default: a fresh temporary folder; the path is printed); no tracked file is written.
e2e: $(E2E_STAMP)
	$(BIN)/python -m pytest $(E2E_TESTS) -v $(E2E_ARGS)

# The widget benchmark: the drag tests of tests_e2e, BENCH_WIDGETS_RUNS times; the median goes into
# the widget.* keys of benchmarks/results.json and, beside the targets, into benchmarks/widgets.md.
bench-widgets: $(E2E_STAMP)
	$(BIN)/python benchmarks/bench_widgets.py --runs $(BENCH_WIDGETS_RUNS)

versions: $(STAMP)
	@$(BIN)/python tools/versions.py

BENCH_STAMP := $(VENV)/.installed-bench

$(BENCH_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	@touch $@

bench: $(BENCH_STAMP) bench-widgets
	$(BIN)/python benchmarks/run.py

# The web edition (README: "The web edition"). Installing needs PyPI and the npm
# registry (once); the build itself runs offline: `make book-offline` runs it in a
# network namespace without any network but loopback (Linux, root or user namespaces).
BOOK_STAMP   := $(VENV)/.installed-book
BOOK_BUILD   ?= build/book
MATHJAX_VER  := 3.2.2
MATHJAX_JS   := $(BOOK_BUILD)/vendor/node_modules/mathjax/es5/tex-chtml.js
SPHINX_BOOK  = $(BIN)/python -m sphinx -b html -W --keep-going -q -c docs . $(BOOK_BUILD)/html

$(BOOK_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,book]"
	@touch $@

# Everything make test, make e2e and make book need, in one pip run (what CI installs): one
# resolution instead of three, and no byte-compiling of every installed file up front (Python
# writes the bytecode of what is imported on first use); half the time of the three steps.
install-all: | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet --no-compile -e ".[test,e2e,book]"
	@touch $(STAMP) $(E2E_STAMP) $(BOOK_STAMP)

$(MATHJAX_JS):
	@command -v npm >/dev/null 2>&1 || { echo "make book needs npm to install MathJax $(MATHJAX_VER) (apt-get install npm, or any Node.js)" >&2; exit 1; }
	npm install --prefix $(BOOK_BUILD)/vendor --no-save --no-audit --no-fund --loglevel=error mathjax@$(MATHJAX_VER)
	@test -f $@

book: $(BOOK_STAMP) $(MATHJAX_JS)
	NUMPHOT_BOOK_BUILD=$(abspath $(BOOK_BUILD)) $(SPHINX_BOOK)
	@echo "book: $(BOOK_BUILD)/html/index.html"

book-offline: $(BOOK_STAMP) $(MATHJAX_JS)
	unshare -n sh -c 'ip link set lo up && NUMPHOT_BOOK_BUILD=$(abspath $(BOOK_BUILD)) $(SPHINX_BOOK)'
	@echo "book (built without network): $(BOOK_BUILD)/html/index.html"
