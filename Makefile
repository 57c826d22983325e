# planetary_ros: `make run` (the main job) and `make test`. `make setup` installs what the
# main job needs; `make setup-test` adds the test clients (Node.js packages, a browser).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
ENV := source tools/env.sh $(VENV) &&

MSG_SRCS := $(wildcard msg_defs/planetary_rig_msgs/msg/*.msg) \
            msg_defs/planetary_rig_msgs/CMakeLists.txt msg_defs/planetary_rig_msgs/package.xml

STAMP_CHECK := $(VENV)/.stamp-check
STAMP_ROS := $(VENV)/.stamp-ros
STAMP_MSGS := $(VENV)/.stamp-msgs
STAMP_PROJECT := $(VENV)/.stamp-project
STAMP_DEV := $(VENV)/.stamp-dev
STAMP_NODE := $(VENV)/.stamp-node
STAMP_BROWSER := $(VENV)/.stamp-browser
STAMP_NETFILTER := $(VENV)/.stamp-netfilter

DURATION ?= 20
CONFIG ?= rig
RUN_OUT ?= bags/runs

.PHONY: setup setup-test test run lint bench clean lock

# The main job: the venv with ROS 2, the interface package and the project.
setup: $(STAMP_PROJECT) $(STAMP_MSGS)

# The tests also need pytest and the other dev extras, decode bags with Foxglove's own
# libraries (Node.js), open the HTML report in a headless browser and make packet loss on
# a link between two network namespaces (nftables); none of it is needed to run the rig.
setup-test: setup $(STAMP_DEV) $(STAMP_NODE) $(STAMP_BROWSER) $(STAMP_NETFILTER)

$(STAMP_CHECK): tools/setup.sh
	@tools/setup.sh check
	@mkdir -p $(VENV) && touch $@

$(STAMP_ROS): $(STAMP_CHECK) requirements/ros-jazzy.txt requirements/constraints.txt tools/repair_ros_cmake.py
	tools/setup.sh ros $(VENV)
	@touch $@

$(STAMP_MSGS): $(STAMP_ROS) $(MSG_SRCS)
	tools/setup.sh msgs $(VENV)
	@touch $@

$(STAMP_NODE): $(STAMP_CHECK) tools/foxglove/package.json tools/foxglove/package-lock.json
	tools/setup.sh node
	@touch $@

$(STAMP_BROWSER): $(STAMP_CHECK)
	tools/setup.sh browser
	@touch $@

$(STAMP_NETFILTER): $(STAMP_CHECK)
	tools/setup.sh netfilter
	@touch $@

$(STAMP_PROJECT): $(STAMP_ROS) pyproject.toml setup.py requirements/constraints.txt
	tools/setup.sh project $(VENV)
	@touch $@

$(STAMP_DEV): $(STAMP_PROJECT)
	tools/setup.sh dev $(VENV)
	@touch $@

test: setup-test
	@$(ENV) python -m pytest $(PYTEST_ARGS)

run: setup
	@mkdir -p $(RUN_OUT) && $(ENV) planetary-rig up $(CONFIG) --duration $(DURATION) \
		--record $(RUN_OUT)/$(CONFIG)-$$(date +%Y%m%d-%H%M%S)

lint: setup $(STAMP_DEV)
	@$(ENV) ruff check . && ruff format --check . && lint-imports

# bench/foxglove.py drives Foxglove's own client (Node.js); the other benches need setup only.
bench: setup $(STAMP_NODE)
	@$(ENV) for b in bench/*.py; do python "$$b" || exit $$?; done

# Regenerate the pins from the current venv (after a deliberate upgrade).
lock: setup $(STAMP_DEV)
	@{ head -n 2 requirements/constraints.txt; $(PY) -m pip freeze --exclude-editable | grep -iv "^planetary"; } > requirements/constraints.tmp && mv requirements/constraints.tmp requirements/constraints.txt

clean:
	rm -rf build $(VENV)
