# superlub: `make demo` runs the main job, `make test` runs the tests.
# Both install what is missing first (tools/bootstrap.sh) and nothing when all is there.
VENV  := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow lint bench clean

$(STAMP): pyproject.toml tools/bootstrap.sh tools/constraints.txt
	bash tools/bootstrap.sh
	touch $(STAMP)

# The main job (docs/report.md): does the tethered reduction hold on the paper's pattern, up to
# which load, and what F_trans does each model give? The dolfinx FE on the pattern at 1 and
# 2 mN, the cross-check of both reductions against the boundary-element continuum at 1-17 mN
# (which first says how the boundary elements agree per bump with that FE), the reductions'
# sweep of the default scene, the dynamic protocol at 10 mN, the continuum sliding on a Hertz
# contact (its convergence studies: docs/validation.md); one HTML report that opens with the
# verdict. Each step is its own process (VTK cannot render next to dolfinx), cached, logged in
# out/demo/logs/ and recorded in out/demo/steps.json: a failed step does not stop the others
# or the report, which shows it as FAILED, and `steps check` then makes `make demo` exit
# non-zero.
DEMO := out/demo
STEP := $(VENV)/bin/python -m continuum.report.steps

demo: $(STAMP)
	@rm -f $(DEMO)/steps.json
	-$(STEP) run $(DEMO) patterned -- $(VENV)/bin/superlub fe scenes/demo/patterned.toml --out $(DEMO)/patterned
	-$(STEP) run $(DEMO) compare -- $(VENV)/bin/superlub compare scenes/demo/compare.toml --friction --cross-check $(DEMO)/patterned --out $(DEMO)/compare
	-$(STEP) run $(DEMO) dem -- $(VENV)/bin/superlub dem scenes/default.toml --out $(DEMO)/dem
	-$(STEP) run $(DEMO) dynamic -- $(VENV)/bin/superlub dem scenes/demo/dynamic.toml --out $(DEMO)/dynamic
	-$(STEP) run $(DEMO) sliding -- $(VENV)/bin/superlub fe scenes/demo/sliding.toml --out $(DEMO)/sliding
	$(VENV)/bin/superlub report $(DEMO) --title "superlub demo: does the tethered reduction hold on the paper's pattern?"
	@$(STEP) check $(DEMO)

# Two pytest workers (pytest-xdist), one per core; a test file stays on one worker (its
# module fixtures are built once). The tests' meshes are built once however many ask
# (meshes.build_mesh's lock).
test: $(STAMP)
	$(VENV)/bin/python -m pytest -n 2 --dist loadfile

# ruff (pyproject.toml [tool.ruff]): pyflakes, pycodestyle, import order, numpy rules;
# mypy (pyproject.toml [tool.mypy]): the type hints of dem_ref, meshes and continuum but fe/
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

test-slow: $(STAMP)
	$(VENV)/bin/python -m pytest -m slow

# the reductions' benchmark (bench/dem.json), then docs/performance.md from every bench/*.json
bench: $(STAMP)
	$(VENV)/bin/python bench/dem.py
	$(VENV)/bin/python tools/performance_page.py

clean:
	rm -rf out .pytest_cache
