# fricomp: the two commands of the README are `make demo` and `make test`.
# Both create a local virtual environment (.venv) and install the package into it,
# which compiles the C core; nothing outside this directory is touched.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.fricomp-installed
CORE_SOURCES := $(wildcard csrc/fricomp/*.c csrc/fricomp/*.h) build_core.py setup.py pyproject.toml

.PHONY: all install demo test ctest pytest rtsan bench fmu figures clean

all: test

$(STAMP): $(CORE_SOURCES)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	@touch $@

install: $(STAMP)

## The main job: reproduce the paper's figures into out/paper/
demo: install
	$(VENV)/bin/fricomp run paper

## Every test: the C core's own tests (double, float, ASan+UBSan), the Python suite, and
## the real-time loop's tests again on its ASan+UBSan build
test: install ctest pytest rtsan

ctest:
	$(MAKE) -C tests/c all

pytest: install
	$(PY) -m pytest -q

rtsan: install
	$(MAKE) -C rt asan
	FRICOMP_RT_BUILD=build-asan $(PY) -m pytest -q tests/test_realtime.py

bench: install
	$(PY) bench/run_all.py

## FMI 2.0 co-simulation FMUs of the paper's controller and plant into out/fmu/ (docs/fmi.md)
fmu: install
	$(VENV)/bin/fricomp fmu controller --out out/fmu/fricomp_controller.fmu
	$(VENV)/bin/fricomp fmu controller --preset paper_neurofuzzy --pretrain --out out/fmu/fricomp_neurofuzzy.fmu
	$(VENV)/bin/fricomp fmu plant --out out/fmu/fricomp_plant.fmu

## Refresh the README's figures from a fresh `make demo` run
figures: demo
	cp out/paper/fig5/fig5.png out/paper/fig6/fig6.png out/paper/fig8/fig8.png docs/img/
	cp out/paper/fig8/jacobian.png docs/img/fig8-jacobian.png

clean:
	rm -rf build out src/fricomp/_core*.so src/*.egg-info
	$(MAKE) -C tests/c clean
