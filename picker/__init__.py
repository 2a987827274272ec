"""picker-bench: a reproducible harness for the Picker (a DQN that picks among existing sub-policies).

The stages, in pipeline order, each a folder (its logic, and ``cli.py`` for ``python -m picker <stage>``),
a rule file ``workflow/rules/<stage>.smk`` and rules of the same name:

``config`` (config.py) -> ``subpolicies`` -> ``imports`` -> ``scenarios`` -> ``pickers`` -> ``baselines``
-> ``stats`` -> ``report``.

Shared by all: ``config`` (the typed config), ``layout`` (every results path and statistics table),
``workflow`` (the Snakemake glue), ``envspec`` and ``wrappers`` (environments), ``subpolicy`` (loading a
trained policy), ``io`` (atomic files, records) and ``resources`` (measured throughput, job limits).
"""

__version__ = "0.1.0"
