# Every target makes its own virtual environment on first use.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
MISSION ?= missions/competition.yaml
SEED   ?= 1

.PHONY: setup system test sim lint bench fuzz clean

# System programs some tests use: Graphviz's dot (istallion show --format svg/png) and
# Chromium (the web monitor's browser tests, through Playwright: plugins/monitor).
# Installed with apt-get where it is missing and we may (root, as in CI).
system:
	@command -v dot >/dev/null 2>&1 || { \
	  if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	    echo "installing graphviz (apt-get)"; \
	    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz >/dev/null; \
	  else echo "note: graphviz is not installed; the svg/png tests of istallion show are skipped"; fi; }
	@command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || { \
	  if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	    echo "installing chromium (apt-get)"; \
	    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else echo "note: chromium is not installed; the web monitor's browser tests are skipped"; fi; }

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,view,dask]'
	# MAVProxy as a real ground station for the link tests; its GUI deps are not needed
	$(PY) -m pip install -q --no-deps mavproxy
	touch $(STAMP)

setup: $(STAMP)

test: $(STAMP) system
	$(VENV)/bin/lint-imports --no-cache
	$(PY) -m pytest -q

sim: $(STAMP)
	$(VENV)/bin/istallion sim $(MISSION) --seed $(SEED) --out out/$(basename $(notdir $(MISSION)))

bench: $(STAMP)
	for b in benchmarks/[!_]*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

# the long fuzz of the file loaders (tests/test_fuzz_files.py runs a bounded one in `make test`)
FUZZ_CASES ?= 4000
fuzz: $(STAMP)
	$(PY) benchmarks/fuzz_files.py --cases $(FUZZ_CASES) --seed $(SEED)

clean:
	rm -rf $(VENV) out *.egg-info
