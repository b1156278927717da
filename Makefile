# DrapeCap: `make demo` runs the main job on the bundled sample take, `make test` runs every test.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DEMO_OUT ?= out/demo

.PHONY: all venv link test test-core test-blender demo validate clean

all: test

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

venv: $(STAMP) link

# The import name is `drapecap` whatever this checkout's folder is called.
link: $(STAMP)
	@ln -sfn "$(CURDIR)" "$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/drapecap"

test: venv
	$(PY) -m pytest -q tests
	$(MAKE) --no-print-directory validate

test-core: venv
	$(PY) -m pytest -q tests/core

test-blender: venv
	$(PY) -m pytest -q tests/blender

# Blender's own extension CLI, bundled with the bpy module (found without importing bpy).
validate: venv
	ext="$$($(PY) -c 'from drapecap.packaging.extension_cli import blender_ext_path; print(blender_ext_path())')" && \
	  test -f "$$ext" && $(PY) "$$ext" validate .

demo: venv
	$(PY) -m drapecap demo --out $(DEMO_OUT)

clean:
	rm -rf $(VENV) $(VENV313) build dist out

# --- Installable extension (docs/install.md): one zip per platform with bundled scipy/OpenCV wheels. ---
# Wheels are downloaded once into $XDG_CACHE_HOME/drapecap-wheels (or ~/.cache/drapecap-wheels).
.PHONY: package package-linux test-compat

package: venv
	$(PY) -m drapecap.packaging --out dist

package-linux: venv
	$(PY) -m drapecap.packaging --platform linux-x64 --out dist

# Compatibility run of tests/blender on Python 3.13 with the newest bpy served for it (not part of `make test`).
# numpy and bpy are left to pip (requirements.txt pins the 3.11 ones); the other pins are kept.
PYTHON313 ?= python3.13
VENV313   := .venv313
PY313     := $(VENV313)/bin/python
PYENV313   = $(shell pyenv versions --bare 2>/dev/null | grep -E '^3\.13' | tail -1)

$(VENV313)/.installed: requirements.txt
	PYENV_VERSION=$(PYENV313) $(PYTHON313) -m venv $(VENV313)
	$(PY313) -m pip install --quiet --upgrade pip
	grep -v -E '^(bpy|numpy)==' requirements.txt > $(VENV313)/requirements-compat.txt
	$(PY313) -m pip install --quiet bpy -r $(VENV313)/requirements-compat.txt
	ln -sfn "$(CURDIR)" "$$($(PY313) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/drapecap"
	touch $@

test-compat: $(VENV313)/.installed
	$(PY313) -c 'import sys, bpy, numpy, scipy, cv2; print("Python", sys.version.split()[0], "bpy", bpy.app.version_string, "numpy", numpy.__version__, "scipy", scipy.__version__, "cv2", cv2.__version__)'
	$(PY313) -m pytest -q tests/blender
