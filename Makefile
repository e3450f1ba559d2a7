# creator_nb: the two commands a fresh machine needs are `make app` and `make test`.
PYTHON ?= python3
PORT ?= 8888

.PHONY: install install-app app voila test test-fast bench clean

install:
	$(PYTHON) -m pip install --quiet -e ".[test]"
	if command -v npm >/dev/null; then npm ci --no-audit --no-fund --silent; fi

install-app:
	$(PYTHON) -m pip install --quiet -e ".[app]"

## The main job: JupyterLab on the app notebook, with the built-in example drawing.
app: install-app
	$(PYTHON) -m jupyter lab notebooks/app.ipynb --port=$(PORT) --ip=127.0.0.1 \
	    $$( [ "$$(id -u)" = 0 ] && echo --allow-root )

## The same app for a classroom, without code cells (Voila): preheated kernels, kernels of closed tabs
## shut down, idle ones culled, nothing fetched from the internet (README: A class on one server).
## VOILA_IP=0.0.0.0 serves the class's network; CLASS_SIZE=N preheats N kernels (default: classroom/voila.json's 30).
VOILA_IP ?= 127.0.0.1
CLASS_SIZE ?=
VOILA_CMD = JUPYTER_PATH=$(CURDIR)/classroom/jupyter$${JUPYTER_PATH:+:$$JUPYTER_PATH} \
	$(PYTHON) -m voila notebooks/classroom.ipynb --port=$(PORT) --Voila.ip=$(VOILA_IP) --no-browser \
	--Voila.config_file_paths=$(CURDIR)/classroom \
	$(if $(CLASS_SIZE),--VoilaConfiguration.default_pool_size=$(CLASS_SIZE))
voila: install-app
	$(VOILA_CMD)

## The import-linter contracts (pyproject.toml), then every test: unit, property, widget, notebooks (nbval) and the browser end-to-end tests.
test: install
	bash scripts/ensure_chromium.sh
	bash scripts/ensure_node.sh
	PYTHONPATH=.$${PYTHONPATH:+:$$PYTHONPATH} lint-imports --no-cache
	$(PYTHON) -m pytest --nbval-lax -p no:cacheprovider --junitxml=artifacts/test-results.xml

## Without the browser tests.
test-fast: install
	PYTHONPATH=.$${PYTHONPATH:+:$$PYTHONPATH} lint-imports --no-cache
	$(PYTHON) -m pytest --nbval-lax -p no:cacheprovider -m "not e2e"

bench: install
	$(PYTHON) benchmarks/bench_modeling.py

clean:
	rm -rf build dist *.egg-info .pytest_cache
