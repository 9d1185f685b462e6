# superlub: `make demo` runs the main job, `make test` runs the tests.
# Both install what is missing first (tools/bootstrap.sh) and nothing when all is there.
VENV  := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow lint bench clean

$(STAMP): pyproject.toml tools/bootstrap.sh
	bash tools/bootstrap.sh
	touch $(STAMP)

# The main job (docs/report.md): the reductions' sweep of the default scene, the continuum
# model at two loads, a 3-level refinement study of the Hertz check, one HTML report.
# Each step is its own process (VTK cannot render next to dolfinx) and is cached; a step
# that fails (recorded in its results.json) does not stop the report.
demo: $(STAMP)
	-$(VENV)/bin/superlub dem scenes/default.toml --out out/demo/dem
	-$(VENV)/bin/superlub fe scenes/demo/patterned.toml --out out/demo/fe
	-$(VENV)/bin/superlub refine scenes/demo/hertz.toml --levels 0..2 --out out/demo/refine
	$(VENV)/bin/superlub report out/demo --title "superlub demo: the default scene"

test: $(STAMP)
	$(VENV)/bin/python -m pytest

# ruff (pyproject.toml [tool.ruff]): pyflakes, pycodestyle, import order, numpy rules
lint: $(STAMP)
	$(VENV)/bin/ruff check .

test-slow: $(STAMP)
	$(VENV)/bin/python -m pytest -m slow

bench: $(STAMP)
	$(VENV)/bin/python bench/dem.py

clean:
	rm -rf out .pytest_cache
