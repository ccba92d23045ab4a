# Posture: build, test and demo. Every target uses the project's own environments:
# .venv/ (numpy, pytest, bpy 5.0) and, for the Blender 4.5 LTS tests, .venv-bpy45/.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
VENV45 := .venv-bpy45
STAMP45 := $(VENV45)/.installed

.PHONY: setup setup-bpy45 test test-core demo package library clean

setup: $(STAMP)

$(STAMP): requirements.txt requirements-blender.txt
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (Posture needs Python 3.11, as Blender 4.5 and 5.0 do)"; exit 2; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt -r requirements-blender.txt
	$(PY) -c "from core.builtin import load_builtin_library as l, builtin_path as p; print(len(l()), 'built-in postures in', p())"
	touch $(STAMP)

setup-bpy45: $(STAMP45)

$(STAMP45): requirements-bpy45.txt
	test -x $(VENV45)/bin/python || $(PYTHON) -m venv $(VENV45)
	$(VENV45)/bin/python -m pip install --quiet --upgrade pip
	$(VENV45)/bin/python -m pip install --quiet -r requirements-bpy45.txt
	touch $(STAMP45)

# everything under Blender 5.0, then the Blender tests again under 4.5 LTS
test: setup setup-bpy45
	$(PY) -m pytest -q
	$(VENV45)/bin/python -m pytest -q tests/blender

test-core: setup
	$(PY) -m pytest -q --ignore=tests/blender

demo: setup
	$(PY) tools/demo.py

package: setup
	$(PY) tools/build_extension.py --output-dir dist

library: setup
	$(PY) -m core build-library builtin -o out/builtin.npz

clean:
	rm -rf $(VENV) $(VENV45) dist out .pytest_cache .hypothesis
