# lce: two commands on a fresh machine —  make run  (main job)  and  make test  (test suite).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CASE ?= cases/microvalve.yaml
OUT ?= out/$(basename $(notdir $(CASE)))

.PHONY: run test test-all bench bench-peers lint study diagram clean venv

$(BIN)/lce: pyproject.toml
	@echo "lce: creating $(VENV) and installing lce with its dependencies (about a minute, once)"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $(BIN)/lce
	@echo "lce: installed; call it as $(BIN)/lce, or run 'source $(BIN)/activate' to have lce on PATH"

venv: $(BIN)/lce

run: venv  ## the main job on the built-in case
	$(BIN)/lce run $(CASE) -o $(OUT)

test: venv  ## the fast default suite (slow studies excluded)
	$(BIN)/python -m pytest -q

test-all: venv  ## everything, slow studies included
	$(BIN)/python -m pytest -q -m "slow or not slow"

bench: venv  ## speed figures: assembly and solve per Newton iteration, solvers, memory
	$(BIN)/python bench/bench_assembly.py
	$(BIN)/python bench/bench_solver.py  # LU vs LDL^T (new/reused analysis), inertia; auto rule
	$(BIN)/python bench/bench_critical.py
	$(BIN)/python bench/bench_wrinkling.py
	$(BIN)/python bench/bench_mesh.py  # the gmsh tetrahedral valve: whole lce run at ~15k and ~110k unknowns
	$(BIN)/python bench/bench_large.py  # one Newton iteration at 205k unknowns: LU vs LDL^T, time and memory (minutes)

bench-peers: venv  ## lce beside FElupe (pip extra 'peers') and CalculiX (ccx on PATH); not in CI
	$(BIN)/python -m pip install --quiet -e ".[peers]"
	$(BIN)/python bench/bench_peers.py

lint: venv
	$(BIN)/ruff check lce_cli tests bench

clean:
	rm -rf out .pytest_cache

study: venv  ## microvalve mesh study and speed-accuracy chart -> docs/ (minutes)
	$(BIN)/python bench/study_microvalve.py --out docs

diagram: venv  ## bilayer shape diagram (Fig. 6): 6 lengths x 3 aspect ratios, 2 workers (~2 min: 102-125 s measured, median 112 s)
	$(BIN)/lce sweep cases/bilayer.yaml --param geometry.aspect_ratio --values 0.5,1,2 \
		--param geometry.length --values 0.5mm,0.75mm,1mm,1.5mm,2mm,3mm --workers 2 \
		-o out/bilayer_sweep --set output.xdmf=false --set output.plots=false --quiet
	$(BIN)/python bench/bilayer_diagram.py out/bilayer_sweep
