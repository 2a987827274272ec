"""Tools kept out of the ``picker`` package: test fixture generators and the paper-scale cost estimate.

* :mod:`tools.fixtures` writes the external checkpoints the import tests and ``config/external.yaml``
  use (``.venv/bin/python -m tools.fixtures fixtures/external``, from the repository root);
* ``tools/scale_estimate.py`` sums a config's expected job seconds into CPU-hours and wall time
  (``.venv/bin/python tools/scale_estimate.py --configfile config/paper.yaml``).

A package so that the tests can ``from tools.fixtures import ...``: pytest puts the repository root on
``sys.path`` (``pythonpath = ["."]`` in pyproject.toml). Not installed with ``picker`` (setuptools
finds ``picker*`` only).
"""
