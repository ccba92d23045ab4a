# Posture: build, test and demo. Every target uses the project's own environments:
# .venv/ (numpy, pytest, bpy 5.0) and, for the Blender 4.5 LTS tests, .venv-bpy45/.
# The optional 2D pose detector (`python -m core detect`) goes into .venv/ too: make setup-detect.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
VENV45 := .venv-bpy45
STAMP45 := $(VENV45)/.installed
STAMP_DETECT := $(VENV)/.detect-installed

.PHONY: setup setup-bpy45 setup-detect test test-core demo package companion library clean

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

# The detector's wheels exist for CPython 3.9-3.12 on linux x86_64, Windows x64 and macOS only
# (requirements-detect.txt). Elsewhere this says so and leaves it out: detect exits 2, its tests skip.
setup-detect: $(STAMP_DETECT)

$(STAMP_DETECT): $(STAMP) requirements-detect.txt
	@if $(PY) -c "import platform as p, sys; sys.exit(not ((3, 9) <= sys.version_info[:2] <= (3, 12) and (p.system(), p.machine().lower()) in {('Linux', 'x86_64'), ('Windows', 'amd64'), ('Darwin', 'x86_64'), ('Darwin', 'arm64')}))"; then \
		echo "$(PY) -m pip install --quiet --no-deps -r requirements-detect.txt"; \
		$(PY) -m pip install --quiet --no-deps -r requirements-detect.txt && \
		$(PY) -c "from core.detect import check_detector; print('2D pose detector:', check_detector())"; \
	else \
		echo "setup-detect: no mediapipe 0.10.21 wheel for this platform: 'python -m core detect' is not available here"; \
	fi
	touch $(STAMP_DETECT)

# everything under Blender 5.0, then the Blender tests again under 4.5 LTS
test: setup setup-bpy45 setup-detect
	$(PY) -m pytest -q
	$(VENV45)/bin/python -m pytest -q tests/blender

test-core: setup
	$(PY) -m pytest -q --ignore=tests/blender

demo: setup
	$(PY) tools/demo.py

package: setup
	$(PY) tools/build_extension.py --output-dir dist

# The Posture Detector companion extension for one platform (PLATFORM=linux-x64, windows-x64,
# macos-arm64 or macos-x64; default this machine's): downloads ~130 MB of pinned wheels, so `make
# test` does not depend on it. WHEELS=DIR takes already downloaded wheels instead.
companion: setup
	$(PY) tools/build_companion.py --output-dir dist $(if $(PLATFORM),--platform $(PLATFORM)) $(if $(WHEELS),--wheels $(WHEELS))

library: setup
	$(PY) -m core build-library builtin -o out/builtin.npz

clean:
	rm -rf $(VENV) $(VENV45) dist out .pytest_cache .hypothesis
