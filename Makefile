# coop_landing: one-command setup, test and demo on Debian 12 (or a machine with
# /opt/ros/noetic). Every target bootstraps what is missing and skips what is there.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
BUILD := $(ROOT)/.build
VENV := $(BUILD)/venv
PY := $(VENV)/bin/python
WS := $(BUILD)/ws
ENV := set +u; source $(ROOT)/setup/env.sh
MSGS := $(wildcard $(ROOT)/msg/*.msg) $(wildcard $(ROOT)/srv/*.srv)
ROSTESTS := $(wildcard $(ROOT)/test/rostest/*.test)
PKG_ENTRIES := package.xml CMakeLists.txt setup.py src nodes msg srv launch urdf config rviz scripts test

.PHONY: setup path test demo lint pytest rostest clean help
.DEFAULT_GOAL := help

help:
	@echo "make setup   install apt packages, venv, pinned PyPI packages, catkin build"
	@echo "make test    setup if needed, then ruff, pytest (unit + sim), rostest"
	@echo "make demo    setup if needed, then one landing through the ROS graph (demo/)"
	@echo "make lint    ruff over the Python sources"
	@echo "make clean   remove the build folder (.build/)"

setup: $(BUILD)/apt.stamp $(VENV)/.stamp $(WS)/.stamp path

# `coop-landing` on the PATH: a link in /usr/local/bin when that is writable and holds no
# other coop-landing; otherwise it says how to run it.
path:
	@link=/usr/local/bin/coop-landing; target=$(ROOT)/scripts/coop-landing; \
	if [ "$$(readlink $$link 2>/dev/null)" = "$$target" ]; then :; \
	elif [ -w /usr/local/bin ] && [ ! -e $$link ] && [ ! -L $$link ]; then \
	  ln -s $$target $$link && echo "coop-landing: linked $$link -> $$target"; \
	else echo "coop-landing: not linked into /usr/local/bin (not writable, or another one is" \
	  "there): run $$target"; fi

$(BUILD)/apt.stamp: $(ROOT)/setup/apt-install.sh $(ROOT)/setup/apt-debian12.txt $(ROOT)/setup/apt-noetic.txt
	@mkdir -p $(BUILD)
	$(ROOT)/setup/apt-install.sh
	@touch $@

$(VENV)/.stamp: $(ROOT)/requirements.txt $(BUILD)/apt.stamp
	@test -x $(PY) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r $(ROOT)/requirements.txt
	@# The library imports without catkin too (pytest, CLI before the first build).
	@echo "$(ROOT)/src" > $$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/coop_landing_src.pth
	@touch $@

$(WS)/.stamp: $(VENV)/.stamp $(ROOT)/package.xml $(ROOT)/CMakeLists.txt $(ROOT)/setup.py $(MSGS)
	@# The package in the workspace is a folder of links to the checkout's top-level
	@# entries, .build excluded: rosrun's `find -L` would otherwise loop through it.
	@mkdir -p $(WS)/src/coop_landing
	@for entry in $(PKG_ENTRIES); do ln -sfn $(ROOT)/$$entry $(WS)/src/coop_landing/$$entry; done
	@if [ -f /opt/ros/noetic/setup.bash ]; then source /opt/ros/noetic/setup.bash; fi; \
	cd $(WS) && catkin_make -DPYTHON_EXECUTABLE=$(PY) -DCATKIN_ENABLE_TESTING=ON \
	  -DCMAKE_BUILD_TYPE=Release > $(BUILD)/catkin_make.log 2>&1 \
	  || { tail -40 $(BUILD)/catkin_make.log; echo "catkin_make failed: see $(BUILD)/catkin_make.log"; exit 1; }
	@echo "catkin: built $(WS) (log: .build/catkin_make.log)"
	@touch $@

lint: setup
	$(VENV)/bin/ruff check $(ROOT)/src $(ROOT)/test $(ROOT)/nodes $(ROOT)/scripts/coop-landing

test: setup
	@$(ENV); $(ROOT)/test/run_all.sh

demo: setup
	@$(ENV); $(ROOT)/scripts/demo $(ROOT)/demo

clean:
	rm -rf $(BUILD)
