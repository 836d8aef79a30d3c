# Two entry points (README): `make reproduce` and `make test`; `make cluster-test` needs root.
# Both create/update the local virtual environment .venv when pyproject.toml changed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
CLUSTER_STAMP := $(VENV)/.installed-cluster
CORES  ?= all
CONFIG ?= config.yaml

.PHONY: reproduce test cluster-test smoke conditions bench report stress timing clean

$(STAMP): pyproject.toml setup.py gpcore/_kernel_values.c gpcore/_half_turn.c
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $(STAMP)

# pytest, hypothesis and scikit-learn (the tests, `make timing`'s reference fit, the benchmarks): not
# needed by the workflow, so `make reproduce` does not wait for them
$(TEST_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(TEST_STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES)

smoke: $(STAMP)
	$(BIN)/snakemake --configfile config.smoke.yaml --cores $(CORES)

# the claims rerun at reduced scale under the data conditions of the config (conditions.smk)
conditions: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) reports/claims_by_condition.md

test: $(TEST_STAMP)
	$(BIN)/python -m pytest

$(CLUSTER_STAMP): $(TEST_STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,cluster]"
	touch $(CLUSTER_STAMP)

# tests/test_cluster.py on a one-node SLURM that tools/slurm_local.sh installs (Debian packages),
# starts, and stops again whether the tests passed or not
cluster-test: $(CLUSTER_STAMP)
	bash tools/slurm_local.sh run $(BIN)/python -m pytest -m cluster

# the numerical stress study (README "Numerical stress study"): its own target, not in `make reproduce`
stress: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) reports/stress.md reports/stress.png

# run time against error (README "Run time against error"): its own target, not in `make reproduce`
timing: $(TEST_STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) reports/timing.md

bench: $(TEST_STAMP)
	$(BIN)/python benchmarks/bench_gpcore.py

report: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --report reports/report.html

clean:
	rm -rf results resources logs .snakemake conditions
