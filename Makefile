# granmix — two entry points: `make run` (main job, sensible defaults) and `make test`.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs

.PHONY: run test lint typecheck wheel-smoke docs install bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,distributed]"
	touch $(STAMP)

install: $(STAMP)

# the documentation tools (the docs extra of pyproject.toml), on top of the test install
$(DOCS_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e ".[test,distributed,docs]"
	touch $(DOCS_STAMP)

# The main job: the diffusion coefficients of an example mixture in both Sonine approximations.
run: $(STAMP)
	$(VENV)/bin/granmix coefficients --dimension 3 --mole-fraction 0.2 --mass-ratio 4 --alpha 0.5:1:6

# The lint first (rule set and why: pyproject.toml, [tool.ruff.lint]), then the tests.
test: lint
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .

# mypy on src/granmix; the strictness (strict on the public API) and why: pyproject.toml [tool.mypy]
typecheck: $(STAMP)
	$(VENV)/bin/mypy

# Build the sdist and wheel, install the wheel (not editable) into a fresh venv outside the
# source tree and smoke-test it there (the commands, the shipped DSMC points): tools/wheel_smoke.sh
wheel-smoke: $(STAMP)
	bash tools/wheel_smoke.sh $(PY)

# The documentation site into docs/_build/html (index.html), from scratch: warnings are errors,
# the tutorials run, then every page is checked in headless Chromium (tools/check_site.py)
docs: $(DOCS_STAMP)
	rm -rf docs/_build docs/auto_tutorials docs/api/generated docs/api/modules.rst docs/cli
	$(PY) -m sphinx -W --keep-going -b html docs docs/_build/html
	$(PY) tools/check_site.py docs/_build/html

bench: $(STAMP)
	$(PY) benchmarks/theory.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis docs/_build docs/auto_tutorials docs/api/generated \
		docs/api/modules.rst docs/cli
