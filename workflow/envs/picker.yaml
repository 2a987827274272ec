# Software of every rule, for `--software-deployment-method conda`. The default deployment is
# install.sh (a venv with constraints.txt); this file pins the same versions.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -c ../../constraints.txt
      - -e ../..
