# Two entry points (README): `make reproduce` and `make test`.
# Both create/update the local virtual environment .venv when pyproject.toml changed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= all
CONFIG ?= config.yaml

.PHONY: reproduce test smoke bench report clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES)

smoke: $(STAMP)
	$(BIN)/snakemake --configfile config.smoke.yaml --cores $(CORES)

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_gpcore.py

report: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --report reports/report.html

clean:
	rm -rf results resources logs .snakemake
