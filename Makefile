# Two entry points for a fresh Debian machine (as root):
#   make demo   set everything up, then run the main job
#   make test   set everything up, then run every test (Python + plunit)
#   make mutate the mutation check (slow; see docs/testing.md)
SHELL := /bin/bash
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup system venv demo test bench lint mutate prolog-params clean

setup: system venv

system:
	@command -v swipl >/dev/null && command -v dot >/dev/null || { \
	    echo "installing swi-prolog-nox and graphviz with apt"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq swi-prolog-nox graphviz; }

venv: $(BIN)/crs

$(BIN)/crs: pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	# Byte-compile the package once: with PYTHONDONTWRITEBYTECODE set, every crs
	# process would otherwise compile it again (0.1-0.3 s of each start).
	$(BIN)/python -m compileall -q crs_py sim/crs_sim
	# Write SWI-Prolog's quick-load files (prolog/*.qlf) once: the first Session
	# does it, and later loads are about 0.3 s faster (docs/architecture.md).
	$(BIN)/python -c 'from crs_py.session import Session; Session().close()'
	touch $(BIN)/crs

demo: setup
	$(BIN)/crs run peg_in_hole --out out/demo --force

test: setup
	$(BIN)/python -m pytest -q

bench: setup
	$(BIN)/crs bench

# Not part of test: one pytest run per mutant, several minutes (docs/testing.md).
mutate: setup
	$(BIN)/python benchmarks/mutation.py

# The knowledge base's copy of the scenario defaults, made from crs_py/scenario.py
# (tests/test_scenario.py fails when it is stale).
prolog-params: setup
	$(BIN)/python -c 'from crs_py.scenario import prolog_table; open("prolog/scenario_params.pl", "w").write(prolog_table())'

lint: setup
	$(BIN)/python -m mypy crs_py sim/crs_sim

clean:
	rm -rf $(VENV) build *.egg-info prolog/*.qlf
