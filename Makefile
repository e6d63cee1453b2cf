# Every target bootstraps .venv on first use; nothing else needs to be installed by hand
# beyond tools/install-system-deps.sh (the ARM cross compiler and QEMU).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo lint test verify derive reproduce tune tune-quick identify codegen sil bench \
        test-update system-deps clean help setup

# `make` alone: create .venv (pinned packages, first time only) and say how to enter it.
setup: $(STAMP)
	@echo "environment ready: in each new shell, run  source .venv/bin/activate  before the python commands"
	@$(MAKE) --no-print-directory help

help:
	@echo "make / make setup - create .venv (the pinned Python packages); then: source .venv/bin/activate"
	@echo "make help        - this list"
	@echo "make demo        - the main job end to end (derive, reproduce, tune --quick, identify, codegen, SIL)"
	@echo "make lint        - ruff over the tree (configuration in pyproject.toml)"
	@echo "make test        - ruff, then the test suite (fast sample of the long checks)"
	@echo "make verify      - the full verification (all long checks, sanitizers, QEMU)"
	@echo "make derive      - regenerate derivations/generated/ (report.md, checks.json, law_hashes.json)"
	@echo "make reproduce   - closed-loop reproduction of the paper's Figs. 3-15"
	@echo "make tune        - tune gains and the trade-off sweep (python tuning/optimize.py): tuning/gains.json"
	@echo "make tune-quick  - a short tuning (python tuning/optimize.py --quick): build/gains_quick.json"
	@echo "make identify    - identify the slip of a simulated log with known slip (tuning/identify.py --example)"
	@echo "make codegen     - regenerate codegen/generated/ (C code)"
	@echo "make sil         - the generated C against the Python reference (python -m verify.c.sil)"
	@echo "make bench       - benchmarks, printed beside their baselines"
	@echo "make test-update - regenerate every committed generated file"
	@echo "make system-deps - install the ARM cross compiler, QEMU and CMake (tools/install-system-deps.sh)"
	@echo "make clean       - remove build/ and the pytest cache"
	@echo "every command also as: asmc COMMAND (asmc --help lists them)"

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev,physics,docs]'
	@touch $(STAMP)

system-deps:
	bash tools/install-system-deps.sh

demo: $(STAMP)
	$(PY) -m derivations
	$(PY) -m verify.paper.reproduce
	$(PY) tuning/optimize.py --quick
	$(PY) tuning/identify.py --example
	$(PY) -m codegen
	$(PY) -m verify.c.sil

# ruff over the tree (configuration in pyproject.toml): any finding fails `make test`
lint: $(STAMP)
	$(VENV)/bin/ruff check --quiet .

# the lint, then the fast tests spread over the machine's cores (pytest-xdist), a file's tests on one
# worker (its module fixtures computed once) and the report's SymPy checks with it (tests/conftest.py);
# hypothesis's plugin, where installed, is not loaded: no test uses it and it costs every worker 1 s
test: lint
	$(PY) -m pytest -q -m "not slow" -n auto --dist loadfile -p no:hypothesispytest

verify: $(STAMP)
	$(PY) -m pytest -q
	$(PY) -m verify.c.pil

derive: $(STAMP)
	$(PY) -m derivations

reproduce: $(STAMP)
	$(PY) -m verify.paper.reproduce

# the committed gains.json: the default tuning plus the commanded-speed trade-off sweep
tune: $(STAMP)
	$(PY) tuning/optimize.py --sweep peak_command=5,10,20,40,80

tune-quick: $(STAMP)
	$(PY) tuning/optimize.py --quick

identify: $(STAMP)
	$(PY) tuning/identify.py --example

codegen: $(STAMP)
	$(PY) -m codegen

sil: $(STAMP)
	$(PY) -m verify.c.sil

bench: $(STAMP)
	$(PY) -m verify.bench

test-update: $(STAMP)
	$(PY) -m pytest -q -m "not slow" --update tests/test_generated_current.py

clean:
	rm -rf build .pytest_cache
