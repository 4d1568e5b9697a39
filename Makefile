# The two commands of the README: `make serve` and `make test`. Everything else is a step of them.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PY_STAMP := $(VENV)/.installed
# uv installs the locked Python dependencies (uv.lock); pip only bootstraps this exact uv.
UV_VERSION := 0.13.8
UV := $(BIN)/uv
NODE_STAMP := node_modules/.installed
CLIENT_SOURCES := $(shell find client/src -type f 2>/dev/null) client/index.html client/vite.config.ts client/package.json
PORT ?= 8000
DEMO_DB ?= sqlite:///data/demo.sqlite3

.PHONY: serve test setup build bytecode checks lint typecheck pytest e2e client-test openapi clean reproduce lock

serve: setup build bytecode
	$(BIN)/remotehri serve experiments/demo/Experiment.json --host 127.0.0.1 --port $(PORT) --database $(DEMO_DB)

# Three lanes at once, each printed whole when it ends: the checks (lint, types, vitest), pytest
# (on every core) and the browser tests (mostly waiting on live trials in real time).
test: setup build bytecode
	scripts/system-deps.sh
	@set -e; PGURL=$$(scripts/postgres.sh start); \
	REMOTEHRI_TEST_POSTGRES_URL=$$PGURL REMOTEHRI_REQUIRE_POSTGRES=1 \
	$(MAKE) --no-print-directory -j3 --output-sync=target checks pytest e2e

checks: setup
	$(MAKE) --no-print-directory lint
	$(MAKE) --no-print-directory client-test

pytest: $(PY_STAMP)
	$(BIN)/pytest -q -p no:cacheprovider -n auto --maxprocesses=4

setup: $(PY_STAMP) $(NODE_STAMP)

# --locked: a pyproject.toml whose ranges the lock no longer satisfies fails here (run `make lock`)
# instead of silently resolving something new; --inexact keeps the bootstrap uv in the venv.
$(PY_STAMP): pyproject.toml uv.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	test -x $(UV) && $(UV) --version | grep -qF ' $(UV_VERSION)' || \
		$(BIN)/python -m pip install -q --disable-pip-version-check 'uv==$(UV_VERSION)'
	UV_PYTHON_DOWNLOADS=never $(UV) sync --locked --inexact --extra dev --quiet --compile-bytecode
	touch $@

# Python reads compiled bytecode even where PYTHONDONTWRITEBYTECODE=1 keeps it from writing
# any: without it every start compiles some 900 modules (docs/deploying.md, "Start-up").
bytecode: $(PY_STAMP)
	$(BIN)/python -m compileall -q -j 0 server stimuli benchmarks tests

# Upgrade the locked versions within pyproject.toml's ranges (then run `make test` and commit
# uv.lock): `make lock` upgrades everything, `make lock PACKAGE=numpy` one package.
lock:
	test -x $(UV) || { test -x $(BIN)/python || $(PYTHON) -m venv $(VENV); \
		$(BIN)/python -m pip install -q --disable-pip-version-check 'uv==$(UV_VERSION)'; }
	$(UV) lock $(if $(PACKAGE),--upgrade-package $(PACKAGE),--upgrade)

$(NODE_STAMP): package.json package-lock.json client/package.json
	npm ci --no-audit --no-fund --loglevel=error
	touch $@

build: client/dist/index.html

client/dist/index.html: $(NODE_STAMP) $(CLIENT_SOURCES)
	npm run build --silent

# The client's, browser tests' and JS benchmarks' format and lint (Biome, biome.jsonc) and the
# client's import layers (dependency-cruiser, .dependency-cruiser.cjs); `npm run format` fixes the format.
lint: $(PY_STAMP) $(NODE_STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports
	npm run typecheck --silent
	npm run lint --silent

client-test: $(NODE_STAMP)
	npm test --silent

e2e: setup build
	node --test --test-concurrency=1 tests/e2e/

openapi: $(PY_STAMP)
	$(BIN)/remotehri openapi --out client/openapi.json
	npm run gen:api --silent -w client

# Every script runs, whatever an earlier one found; the ones that exited non-zero (a target
# missed, a result the dissertation does not support) are listed at the end, and make fails.
reproduce: setup build
	@failed=""; \
	for script in benchmarks/*.py benchmarks/*.mjs; do \
		echo "== $$script"; \
		case $$script in *.py) run="$(BIN)/python";; *) run=node;; esac; \
		$$run $$script || failed="$$failed $$script"; \
	done; \
	if [ -n "$$failed" ]; then echo "== exited non-zero:$$failed"; exit 1; fi

clean:
	rm -rf $(VENV) node_modules client/node_modules client/dist
