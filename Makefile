# DrapeCap: `make demo` runs the main job on the bundled sample take, `make test` runs every test.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
BLENDER_EXT = $(shell $(PY) -c 'import pathlib, bpy; print(next(pathlib.Path(bpy.__file__).parent.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py")))' 2>/dev/null)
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

validate: venv
	$(PY) "$(BLENDER_EXT)" validate .

demo: venv
	$(PY) -m drapecap demo --out $(DEMO_OUT)

clean:
	rm -rf $(VENV) build dist out
