# legstudio — set-up, run, test, bench.  `make run` and `make test` are the README's two commands.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup run test lint bench fingerprints clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

run: setup
	$(BIN)/legstudio studio

lint: setup
	$(BIN)/ruff check numerics app planner robots terrains sim bench tests examples
	$(BIN)/ruff format --check numerics app planner robots terrains sim bench tests examples
	$(BIN)/pyright

test: lint
	$(BIN)/python -m pytest -n 2 --dist worksteal --timeout 900 -q --durations=15

# the committed fingerprints of every built-in scenario (tests/golden/fingerprints/, issue 17);
# regenerate after a change of results and explain the diff in the commit
fingerprints: setup
	$(BIN)/legstudio scenarios | xargs -P 2 -I{} $(BIN)/legstudio plan {} --no-motion -q \
	  -o /tmp/legstudio-fp-{}.plan.json --fingerprint tests/golden/fingerprints/{}.json

bench: setup
	$(BIN)/python -m bench --out BENCHMARKS.md

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
