# Every target makes its own virtual environment on first use.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
MISSION ?= missions/competition.yaml
SEED   ?= 1

.PHONY: setup test sim lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,view,dask]'
	# MAVProxy as a real ground station for the link tests; its GUI deps are not needed
	$(PY) -m pip install -q --no-deps mavproxy
	touch $(STAMP)

setup: $(STAMP)

test: $(STAMP)
	$(VENV)/bin/lint-imports --no-cache
	$(PY) -m pytest -q

sim: $(STAMP)
	$(VENV)/bin/istallion sim $(MISSION) --seed $(SEED) --out out/$(basename $(notdir $(MISSION)))

bench: $(STAMP)
	for b in benchmarks/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) out *.egg-info
