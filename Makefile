# Two commands on a fresh Debian 12: `make demo` and `make test` (see README.md).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
CPP_BUILD := build/cpp
APT_PACKAGES := build-essential cmake ninja-build pkg-config git libvisp-dev libgtest-dev python3-dev python3-venv xvfb xauth
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
SOURCES := $(shell find CMakeLists.txt pyproject.toml visp_active python examples data benchmarks -type f \( -name '*.cpp' -o -name '*.h' -o -name '*.py' -o -name '*.txt' -o -name '*.toml' -o -name '*.png' \) 2>/dev/null)

.PHONY: demo test system install cpp-test py-test clean

demo: install
	$(VENV)/bin/visp-active paper --mode geometric --out results/paper
	@echo "figure: results/paper/fig1.png"

test: install cpp-test py-test

# System packages: installed only when missing (apt-get; sudo when not root).
system:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q ' installed$$' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:" $$missing; \
	  $(SUDO) apt-get update -qq && $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

$(VPY): | system
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip

# Rebuilt when a source changes; `pip install .` compiles the C++ through scikit-build-core.
$(VENV)/.installed: $(SOURCES) | $(VPY)
	$(VPY) -m pip install -q '.[test]'
	touch $@

install: system $(VENV)/.installed

cpp-test: system
	cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DVISP_ACTIVE_BUILD_TESTS=ON > /dev/null
	cmake --build $(CPP_BUILD)
	ctest --test-dir $(CPP_BUILD) --output-on-failure

py-test: install
	$(VPY) -m pytest -q

clean:
	rm -rf build $(VENV) results
