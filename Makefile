# The README's two set-up commands. Each creates .venv on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
DEMO_DIR ?= demo-output

.PHONY: demo test clean chromium

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[nastran,report,fast]'
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/recla demo beam -o $(DEMO_DIR)/beam --case-set
	$(BIN)/recla demo sclv -o $(DEMO_DIR)/sclv
	$(BIN)/recla demo nastran -o $(DEMO_DIR)/nastran

# The HTML report's browser test drives Debian's chromium through playwright (the test extra;
# never `playwright install`, whose browser download is not used). Installed here where
# missing: as root with apt-get (after apt-get update), or through passwordless sudo.
# Where neither works, the test fails unless RECLA_ALLOW_NO_BROWSER=1 allows it to skip.
chromium:
	@if [ -n "$$CHROMIUM" ] && [ -x "$$CHROMIUM" ]; then \
		echo "chromium: $$CHROMIUM (CHROMIUM)"; \
	elif command -v chromium >/dev/null 2>&1; then \
		echo "chromium: $$(command -v chromium)"; \
	elif [ "$$(id -u)" -eq 0 ]; then \
		echo "installing Debian's chromium (apt-get, as root)"; \
		DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
			chromium >/dev/null && command -v chromium >/dev/null; \
	elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then \
		echo "installing Debian's chromium (apt-get, through sudo)"; \
		sudo DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
		sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
			chromium >/dev/null && command -v chromium >/dev/null; \
	elif [ "$$RECLA_ALLOW_NO_BROWSER" = 1 ]; then \
		echo "chromium is missing and cannot be installed without root:" \
			"the browser test will skip (RECLA_ALLOW_NO_BROWSER=1)" >&2; \
	else \
		echo "chromium is missing, and installing it needs root: run" \
			"'sudo apt-get install -y chromium' (Debian), set CHROMIUM=/path/to/chromium," \
			"or RECLA_ALLOW_NO_BROWSER=1 to let the browser test skip" >&2; \
		exit 1; \
	fi

test: $(VENV)/.installed-test chromium
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/mypy
	$(BIN)/pytest

clean:
	rm -rf $(VENV) $(DEMO_DIR) .pytest_cache .mypy_cache .ruff_cache
