# Two commands on a fresh machine (README): `make demo`, `make test`.
# Every ROS process runs on this machine only, on its own domain (shared/platform.md).
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= $(shell python3 -c 'import random; print(random.randint(100, 200))')

.PHONY: install demo run test experiment figures figures-all clean

$(STAMP): requirements.txt setup.py package.xml $(wildcard msg_defs/msg/*.msg) msg_defs/CMakeLists.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -r requirements.txt
	VENV=$(VENV) tools/build_msgs.sh
	$(VENV)/bin/pip install -q --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

# a full teaching session: four ROS 2 node processes + recorder over DDS, built-in pattern
demo: install
	$(VENV)/bin/contact-path-teach session config/scenarios/pattern05.yaml --out out/demo

# the same session in one process, no ROS
run: install
	$(VENV)/bin/contact-path-teach run config/scenarios/pattern05.yaml --report out/run/report.json

test: install
	$(PY) -m pytest -q

experiment: install
	$(VENV)/bin/contact-path-teach experiment --out out/experiment \
		--optimizer nelder-mead-rotated --optimizer nelder-mead-paper

# re-make the fast benches' data (bench/data/) and every table of docs/ (docs/benchmarks.md);
# python bench/tables.py --list names the others and --make all runs every one
figures: install
	$(PY) bench/tables.py --make fast
	$(PY) tools/reference_tables.py

# every bench's data (hours on a 2-core machine), then every table
figures-all: install
	$(PY) bench/tables.py --make all
	$(PY) tools/reference_tables.py

clean:
	rm -rf build out .pytest_cache
