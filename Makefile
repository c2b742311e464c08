# Two commands on a fresh Debian 12: `make demo` and `make test` (see README.md).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
CPP_BUILD := build/cpp
LIB_BUILD := build/install-test
PREFIX := $(CURDIR)/build/prefix
EXAMPLES := servo-camera servo-viper850
APT_PACKAGES := build-essential cmake ninja-build pkg-config git libvisp-dev libeigen3-dev libgtest-dev python3-dev python3-venv xvfb xauth
DOCS_PACKAGES := doxygen
# the browser the report tests open report.html in (tests/python/report_check.py): without its
# recommends, 9 packages, 113 MB downloaded, 354 MiB installed, 10 s on the project's machine
BROWSER_PACKAGES := chromium
VERSION := $(shell sed -n 's/^project.visp_active VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
# (examples/replay-log is data the package does not hold: remaking it needs no reinstall)
SOURCES := $(shell find CMakeLists.txt pyproject.toml visp_active python examples data benchmarks -type f \( -name '*.cpp' -o -name '*.h' -o -name '*.py' -o -name '*.txt' -o -name '*.toml' -o -name '*.png' \) -not -path 'examples/replay-log/*' 2>/dev/null)

.PHONY: demo test system install cpp-test examples py-test sanitize bench bench-venv docs clean

demo: install
	$(VENV)/bin/visp-active paper --mode geometric --out results/paper
	@echo "figure: results/paper/fig1.png"

test: install cpp-test examples py-test

# System packages: $(call apt_install,LIST[,OPTIONS]) installs those of LIST that are missing
# (apt-get with OPTIONS; sudo when not root).
define apt_install
@missing=$$(for p in $(1); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q ' installed$$' || echo $$p; done); \
if [ -n "$$missing" ]; then \
  echo "installing Debian packages:" $$missing; \
  $(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(2) $$missing; \
fi
endef

system:
	$(call apt_install,$(APT_PACKAGES))

$(VPY): | system
	@echo "creating the virtual environment $(VENV)"
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip

# Rebuilt when a source changes; `pip install .` compiles the C++ through scikit-build-core.
$(VENV)/.installed: $(SOURCES) | $(VPY)
	@echo "pip install: compiling the C++ library, the Python module and visp-active-demo (a few minutes the first time)"
	$(VPY) -m pip install -q '.[test]'
	touch $@
	@echo "installed: activate with '. $(VENV)/bin/activate' to put visp-active and visp-active-demo on the PATH"

install: system $(VENV)/.installed

# The command line is given to the C++ tests: test_sequence_load compares its replay with `visp-active replay`'s.
cpp-test: install
	cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DVISP_ACTIVE_BUILD_TESTS=ON \
	  -DVISP_ACTIVE_CLI=$(CURDIR)/$(VENV)/bin/visp-active > /dev/null
	cmake --build $(CPP_BUILD)
	ctest --test-dir $(CPP_BUILD) --output-on-failure

# The library installed as a C++ user installs it (shared), then each example built outside the tree
# with find_package(visp_active 0.3 REQUIRED COMPONENTS ...) and run: it exits 0 only when it converged;
# tests/outside/core-only asks for COMPONENTS core alone.
# Then recordings replayed (docs/recordings.md): servo-camera's own loop recorded by SequenceRecorder,
# and examples/replay-log, whose figure is build/examples/replay-log/replay.png, by the command line
# and by examples/replay-sequence (C++).
examples: install
	cmake -S . -B $(LIB_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DVISP_ACTIVE_BUILD_TESTS=OFF > /dev/null
	cmake --build $(LIB_BUILD)
	cmake --install $(LIB_BUILD) --prefix $(PREFIX) > /dev/null
	@for ex in $(EXAMPLES); do \
	  cmake -S examples/$$ex -B build/examples/$$ex -G Ninja -DCMAKE_PREFIX_PATH=$(PREFIX) > /dev/null && \
	  cmake --build build/examples/$$ex && build/examples/$$ex/$$ex || exit 1; \
	done
	cmake -S tests/outside/core-only -B build/examples/core-only -G Ninja -DCMAKE_PREFIX_PATH=$(PREFIX) > /dev/null
	cmake --build build/examples/core-only && build/examples/core-only/core-only
	build/examples/servo-camera/servo-camera --record build/examples/servo-camera-record > /dev/null
	$(VENV)/bin/visp-active replay build/examples/servo-camera-record --out build/examples/servo-camera-replay
	$(VENV)/bin/visp-active replay examples/replay-log --out build/examples/replay-log
	cmake -S examples/replay-sequence -B build/examples/replay-sequence -G Ninja -DCMAKE_PREFIX_PATH=$(PREFIX) > /dev/null
	cmake --build build/examples/replay-sequence && build/examples/replay-sequence/replay-sequence examples/replay-log

# The C++ tests under AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow included),
# any report fatal (halt_on_error) but the suppressed ones; run by .ci/run after `make test`.
SANITIZE := -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer # recoverable: for the suppressions
sanitize: system
	cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISP_ACTIVE_BUILD_TESTS=ON \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE)" -DCMAKE_SHARED_LINKER_FLAGS="$(SANITIZE)" > /dev/null
	cmake --build build/asan
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=$(CURDIR)/.ci/ubsan.supp \
	  ctest --test-dir build/asan --output-on-failure

# machinevision-toolbox-python for figure (b) of `visp-active bench`, in its own venv: it pulls
# opencv-python and opencv-contrib-python, which must not sit beside the project's headless OpenCV.
BENCH_VENV := .venv-bench
$(BENCH_VENV)/.installed: | system
	$(PYTHON) -m venv $(BENCH_VENV)
	$(BENCH_VENV)/bin/python -m pip install -q --upgrade pip
	$(BENCH_VENV)/bin/python -m pip install -q 'machinevision-toolbox-python>=2.4'
	touch $@
bench-venv: $(BENCH_VENV)/.installed

bench: install bench-venv
	$(VENV)/bin/visp-active bench --mvtb-python $(BENCH_VENV)/bin/python --json results/bench.json

# chromium only here, where the report tests open report.html in it (its recommends would bring
# systemd and avahi); required, so that a report test never passes by skipping its browser.
py-test: install
	$(call apt_install,$(BROWSER_PACKAGES),--no-install-recommends)
	VISP_ACTIVE_EXAMPLES=$(CURDIR)/build/examples VISP_ACTIVE_REQUIRE_BROWSER=1 $(VPY) -m pytest -q

# The C++ API reference (docs/Doxyfile: the public headers of the four modules) into build/docs/html,
# with Debian's doxygen. Fails on any warning (an undocumented public member, a malformed comment):
# they are all printed, and kept in build/docs/warnings.log. Run by .ci/run after `make test`.
docs:
	$(call apt_install,$(DOCS_PACKAGES))
	@rm -rf build/docs && mkdir -p build/docs
	@VISP_ACTIVE_VERSION=$(VERSION) doxygen docs/Doxyfile 2> build/docs/stderr.log; status=$$?; \
	cat build/docs/warnings.log build/docs/stderr.log >&2; \
	if [ $$status != 0 ] || [ -s build/docs/warnings.log ] || [ -s build/docs/stderr.log ]; then \
	  echo "make docs: failed (doxygen exit $$status; warnings: $$(grep -cE ': (warning|error): ' build/docs/warnings.log), kept in build/docs/warnings.log)" >&2; \
	  exit 1; \
	fi
	@echo "API reference: build/docs/html/index.html"

clean:
	rm -rf build $(VENV) $(BENCH_VENV) results
