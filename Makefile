# fricomp: the two commands of the README are `make demo` and `make test`.
# Both create a local virtual environment (.venv) and install the package into it,
# which compiles the C core; nothing outside this directory is touched.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.fricomp-installed
CORE_SOURCES := $(wildcard csrc/fricomp/*.c csrc/fricomp/*.h) build_core.py setup.py pyproject.toml

.PHONY: all install demo test docs lint layers ctest cmake-check pytest rtsan bench fmu figures clean fuzz fuzz-smoke target-test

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

## Every test: the import layers, the C core's own tests (double, float, ASan+UBSan), the
## core as a CMake package, a fuzz smoke, the firmware build on an emulated Cortex-M4F, the
## Python suite, and the real-time loop's tests again on its ASan+UBSan build
test: install layers ctest cmake-check fuzz-smoke target-test pytest rtsan

ctest:
	$(MAKE) -C tests/c all

## The package's import layers ([tool.importlinter] in pyproject.toml): a cycle or an
## upward import fails
layers: install
	$(VENV)/bin/lint-imports --no-cache

## The C core as a CMake package (csrc/CMakeLists.txt): built, installed under build/cmake/
## and consumed by tests/cmake/ twice, as the default (static, double, with the simulator:
## the C tests against the installed library) and as a firmware build (shared, float, no
## simulator: tests/cmake/controller_only.c); then a copy of csrc/ alone, without the rest of
## the repository, is add_subdirectory()'d by tests/cmake/vendored/ (float, no simulator) and
## controller_only.c runs against it. CMake comes from PyPI into the .venv.
CMAKE       := $(VENV)/bin/cmake
CMAKE_BUILD := build/cmake
define cmake_case
	$(CMAKE) -S csrc -B $(CMAKE_BUILD)/$(1) -DCMAKE_BUILD_TYPE=Release -DFRICOMP_WARNINGS_AS_ERRORS=ON $(2) \
	  > $(CMAKE_BUILD)/$(1).log 2>&1 || { cat $(CMAKE_BUILD)/$(1).log; exit 1; }
	$(CMAKE) --build $(CMAKE_BUILD)/$(1) -j2 >> $(CMAKE_BUILD)/$(1).log 2>&1 || { cat $(CMAKE_BUILD)/$(1).log; exit 1; }
	$(CMAKE) --install $(CMAKE_BUILD)/$(1) --prefix $(CURDIR)/$(CMAKE_BUILD)/prefix-$(1) >> $(CMAKE_BUILD)/$(1).log 2>&1
	$(CMAKE) -S tests/cmake -B $(CMAKE_BUILD)/consumer-$(1) -DCMAKE_PREFIX_PATH=$(CURDIR)/$(CMAKE_BUILD)/prefix-$(1) \
	  >> $(CMAKE_BUILD)/$(1).log 2>&1 || { cat $(CMAKE_BUILD)/$(1).log; exit 1; }
	$(CMAKE) --build $(CMAKE_BUILD)/consumer-$(1) -j2 >> $(CMAKE_BUILD)/$(1).log 2>&1 || { cat $(CMAKE_BUILD)/$(1).log; exit 1; }
	$(VENV)/bin/ctest --test-dir $(CMAKE_BUILD)/consumer-$(1) --output-on-failure
endef

$(CMAKE): | $(STAMP)
	$(PY) -m pip install --quiet "cmake>=3.20"

cmake-check: $(CMAKE)
	rm -rf $(CMAKE_BUILD) && mkdir -p $(CMAKE_BUILD)
	$(call cmake_case,default,)
	$(call cmake_case,firmware,-DBUILD_SHARED_LIBS=ON -DFRICOMP_USE_FLOAT=ON -DFRICOMP_SIMULATION=OFF)
	cp -r csrc $(CMAKE_BUILD)/vendored-csrc
	$(CMAKE) -S tests/cmake/vendored -B $(CMAKE_BUILD)/vendored -DCMAKE_BUILD_TYPE=Release \
	  -DFRICOMP_VENDORED_DIR=$(CURDIR)/$(CMAKE_BUILD)/vendored-csrc > $(CMAKE_BUILD)/vendored.log 2>&1 \
	  || { cat $(CMAKE_BUILD)/vendored.log; exit 1; }
	$(CMAKE) --build $(CMAKE_BUILD)/vendored -j2 >> $(CMAKE_BUILD)/vendored.log 2>&1 || { cat $(CMAKE_BUILD)/vendored.log; exit 1; }
	$(VENV)/bin/ctest --test-dir $(CMAKE_BUILD)/vendored --output-on-failure

## The API reference into build/docs/index.html: the Python docstrings and the C headers
## (docs/api/conf.py), warnings are errors. Installs the `docs` extra's requirements into the
## .venv (read from pyproject.toml, without rebuilding the installed package).
# $(call install_extra,NAME): pip-install the requirements of pyproject.toml's extra NAME
define install_extra
	$(PY) -c 'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["$(1)"]))' > $(VENV)/$(1)-requirements.txt
	$(PY) -m pip install --quiet -r $(VENV)/$(1)-requirements.txt
endef

DOCS_STAMP := $(VENV)/.fricomp-docs
$(DOCS_STAMP): pyproject.toml | $(STAMP)
	$(call install_extra,docs)
	@touch $@

docs: install $(DOCS_STAMP)
	rm -rf build/docs
	$(PY) -m sphinx -b html -W --keep-going -q docs/api build/docs
	@echo "API reference: build/docs/index.html"

## Lint, format, types and layers, in seconds: ruff (lint and format) on src/ tests/ bench/, mypy
## on the package, clang-format on every C file outside the vendored csrc/fmi/fmi2 and
## rt/third_party, and the import layers. The `lint` extra's pinned tools go into the .venv.
## To fix what it reports: .venv/bin/ruff check --fix, .venv/bin/ruff format,
## .venv/bin/clang-format -i <file>.
LINT_STAMP := $(VENV)/.fricomp-lint
$(LINT_STAMP): pyproject.toml | $(STAMP)
	$(call install_extra,lint)
	@touch $@

PY_LINT_DIRS := src tests bench
# the C files git tracks or would add (not ignored ones, such as generated sources), that exist
C_LINT_FILES = $(wildcard $(filter-out csrc/fmi/fmi2/% rt/third_party/%,\
	$(shell git ls-files --cached --others --exclude-standard -- 'csrc/*.[ch]' 'rt/*.[ch]' 'tests/*.[ch]' 'firmware/*.[ch]' 'bench/*.[ch]')))

lint: install $(LINT_STAMP) layers
	$(VENV)/bin/ruff check --quiet --output-format concise $(PY_LINT_DIRS)
	$(VENV)/bin/ruff format --check --quiet $(PY_LINT_DIRS)
	$(VENV)/bin/mypy
	@echo "$(VENV)/bin/clang-format --dry-run -Werror <the $(words $(C_LINT_FILES)) C files>"
	@$(VENV)/bin/clang-format --dry-run -Werror $(C_LINT_FILES)
	@echo "lint: ruff, ruff format, mypy, clang-format ($(words $(C_LINT_FILES)) C files) and layers clean"

## libFuzzer harnesses (tests/fuzz): a time-boxed smoke run of each when clang has
## libFuzzer, otherwise their committed corpus replayed under ASan + UBSan with $(CC)
fuzz-smoke:
	@if $(MAKE) -s -C tests/fuzz check-tools 2>/dev/null; then $(MAKE) -s -C tests/fuzz smoke; else \
	  echo "fuzz-smoke: SKIPPED, clang with libFuzzer not found (Debian: apt-get install clang libclang-rt-14-dev); replaying the corpus instead"; \
	  $(MAKE) -s -C tests/fuzz replay; fi

## Long fuzzing runs: make fuzz FUZZ_SECONDS=3600 [FUZZ_RUNS=N FUZZ_TARGETS=core FUZZ_JOBS=2]
fuzz:
	$(MAKE) -C tests/fuzz fuzz

## The core cross-compiled for a Cortex-M4F and run on QEMU against the host float build
target-test:
	@if $(MAKE) -s -C firmware check-tools 2>/dev/null; then $(MAKE) -s -C firmware test; else \
	  echo "target-test: SKIPPED, arm-none-eabi-gcc/newlib/qemu-system-arm not found (Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)"; fi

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
	$(MAKE) -C tests/fuzz clean
	$(MAKE) -C firmware clean
