# superlub: `make demo` runs the main job, `make test` runs the tests.
# Both install what is missing first (tools/bootstrap.sh) and nothing when all is there.
VENV  := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow bench clean

$(STAMP): pyproject.toml tools/bootstrap.sh
	bash tools/bootstrap.sh
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/superlub dem scenes/default.toml --out out/demo

test: $(STAMP)
	$(VENV)/bin/python -m pytest

test-slow: $(STAMP)
	$(VENV)/bin/python -m pytest -m slow

bench: $(STAMP)
	$(VENV)/bin/python bench/dem.py

clean:
	rm -rf out .pytest_cache
