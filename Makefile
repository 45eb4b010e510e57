# Quick start (fresh machine):  make reproduce   |   make test
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv compile test reproduce bench html pdf app lab clean

# (re)create the virtual environment when it is missing or older than requirements.txt
$(STAMP): requirements.txt pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	@# make this checkout importable from the venv (and its Jupyter kernel) without a build step
	$(PY) -c "import site, pathlib; pathlib.Path(site.getsitepackages()[0], 'prr3-checkout.pth').write_text(str(pathlib.Path.cwd()) + '\\n')"
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	@# prr3's bytecode written once (a shell with PYTHONDONTWRITEBYTECODE set would compile every module in every process)
	$(PY) -m compileall -q prr3
	@# numba's kernels compiled once here, so that no command's first call compiles them; two
	@# processes, one per core (about 75 s an architecture): the 3-PRR and 3-RPR beside the 3-RRR
	$(PY) -m prr3 compile --arch 3-PRR 3-RPR & pid=$$!; $(PY) -m prr3 compile --arch 3-RRR && wait $$pid
	@touch $(STAMP)

venv: $(STAMP)

# the kernels of every architecture into numba's on-disk cache (the venv step does it once; again
# after editing the kernels' sources, or let the first command compile what it needs)
compile: $(STAMP)
	$(PY) -m prr3 compile

# a worker per core (pytest-xdist), each test file on one worker (its module fixtures built once)
test: $(STAMP)
	$(PY) -m pytest -q -n $(or $(TEST_WORKERS),auto) --dist loadfile --nbval tests notebooks

reproduce: $(STAMP)
	$(PY) -m prr3 reproduce

# loci engine throughput vs the stacked-SVD pipeline; writes bench-results.json
bench: $(STAMP)
	$(PY) benchmarks/loci.py

# the paper as one web article (from the committed executed notebooks) in build/html/index.html
html: $(STAMP)
	$(PY) -m prr3 html

# the same article as a PDF, printed by headless Chromium: build/prr3-article.pdf
pdf: $(STAMP)
	$(PY) -m prr3 pdf

# the live explorer in the browser: http://127.0.0.1:8866/ (Ctrl-C stops it)
app: $(STAMP)
	$(PY) -m prr3 app

# JupyterLab on the notebooks (the explorer, notebook 07, needs a live kernel)
lab: $(STAMP)
	$(PY) -m jupyter lab notebooks

clean:
	rm -rf $(VENV) build
