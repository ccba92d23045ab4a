# Posture: build, test and demo. Every target uses the project's own environment in .venv/.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup test demo clean

setup: $(STAMP)

$(STAMP): requirements.txt requirements-blender.txt
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (Posture needs Python 3.11, as Blender 4.5/5.0 do)"; exit 2; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt -r requirements-blender.txt
	touch $(STAMP)

test: setup
	$(PY) -m pytest -q

demo: setup
	$(PY) -m core demo

clean:
	rm -rf $(VENV) dist out .pytest_cache .hypothesis
