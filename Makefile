# drill_sim_ros developer entry points. `make demo` and `make test` set themselves up.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
ISO    := tools/isolated

.PHONY: venv demo test test-profile test-random coverage check lint bench clean

venv: $(STAMP)

INTERFACES := $(wildcard interfaces/simulation_interfaces/*.* interfaces/simulation_interfaces/*/*) \
              tools/build_interfaces.py tools/interfaces/wheel_includes.cmake

$(STAMP): requirements.txt requirements-dev.txt setup.py setup.cfg package.xml $(INTERFACES)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check --upgrade pip
	$(PY) -m pip install -q --disable-pip-version-check -r requirements-dev.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
	@# simulation_interfaces from the project's copy (needs a compiler; says so and goes on without)
	-@$(PY) tools/build_interfaces.py
	@touch $(STAMP)

lint: venv
	$(VENV)/bin/ruff check drill_sim_ros test bench tools

# pytest runs on every core (pytest-xdist, one ROS 2 domain per worker: test/conftest.py);
# `make test JOBS=0` runs serially. pytest exits 5 when it collects no tests: a failure too.
JOBS   ?= auto
PYTEST := $(ISO) $(PY) -m pytest -n $(JOBS) --dist worksteal
COLLECTED = rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest: no tests collected"; fi; exit $$rc

test: lint
	@$(PYTEST); $(COLLECTED)

# The slowest tests and the wall and CPU time per folder: build/test-profile.{md,json}.
test-profile: venv
	@$(PYTEST) -p test.suite_profile --suite-profile=build/test-profile; $(COLLECTED)

# The suite in a shuffled order (pytest-randomly): `make test-random SEED=2`.
SEED ?= 1
test-random: venv
	@$(PYTEST) -p randomly --randomly-seed=$(SEED); $(COLLECTED)

# Line coverage of the package, subprocesses included (.coveragerc): build/coverage/.
coverage: venv
	@rm -rf build/coverage
	-@COVERAGE_FILE=$(CURDIR)/build/coverage/.coverage $(ISO) $(PY) -m coverage run -m pytest \
		-n $(JOBS) --dist worksteal
	@COVERAGE_FILE=$(CURDIR)/build/coverage/.coverage $(PY) -m coverage combine -q
	@COVERAGE_FILE=$(CURDIR)/build/coverage/.coverage $(PY) -m coverage report | tail -1

# The edit loop: lint, then the unit tests of the pure core (physics, bag, control, envs,
# runtime, sweep, wits, the command line, pacing, diagnostics, docstring examples, history
# words): no ROS graph, no colcon, no subprocess (a sweep's local worker pool aside). Tests marked slow
# (they start other programs or a Dask cluster) are left to `make test`.
CHECK_TESTS := test/physics test/bag test/control test/envs test/runtime test/sweep test/wits \
               test/test_cli.py test/test_cli_robustness.py test/test_pacing.py \
               test/test_diagnostics.py test/test_paramfile.py test/project/test_doctests.py \
               test/project/test_no_history.py

check: lint
	$(PY) -m pytest -n $(JOBS) --dist worksteal -m "not slow and not exhaustive" $(CHECK_TESTS)

demo: venv
	$(ISO) $(PY) -m drill_sim_ros.demo --out demo_output

bench: venv
	$(ISO) $(PY) bench/run_all.py

clean:
	rm -rf build install log demo_output .pytest_cache
