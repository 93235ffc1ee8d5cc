# conda / mamba environment of the numphot course; Binder (repo2docker) uses it as is.
#   conda env create -f environment.yml && conda activate numphot
# The same packages as `pip install -e ".[test]"`: the dependencies of pyproject.toml and
# its `test` extra, with the same bounds (tests/test_readme.py keeps the two lists equal),
# so that the conda route runs the same tests as `make test`.
name: numphot
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy>=1.24
  - scipy>=1.10
  - matplotlib>=3.7
  - ipywidgets>=8,<9
  - ipympl>=0.9
  - bqplot>=0.12.42
  - anywidget>=0.9
  - jupyterlab>=4,<5
  - sympy>=1.12
  - ipykernel>=6.25
  - scikit-image>=0.26
  - pytest>=7.4
  - nbval>=0.11
  - hypothesis>=6.80
  - nbformat>=5.9
  - pytest-xdist>=3.8
  - nbgrader>=0.9.6,<0.10
  - ruff>=0.5
  - pip
  - pip:
      - -e .
