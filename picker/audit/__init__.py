"""Audit stage: the claims audit over picker seeds: one look at a fixed design, or seeds in waves until decided.

Config ``audit`` (workflow/schemas/config.schema.yaml). With ``sequential: false`` (a fixed design) the
claims are computed once, on every seed of ``picker.seeds``. With ``sequential: true``:

- The first wave is ``picker.seeds`` (consecutive seeds); each later wave adds the next ``wave`` seeds in
  order (never chosen), up to ``max_seeds`` per configuration. The planned looks are the cumulative seed
  counts (:meth:`picker.config.Audit.looks`), fixed before any result is seen.
- At each look the claims are recomputed on the seeds so far with tests that stay valid however the audit
  stops (:class:`picker.stats.tables.Settings` ``looks``): every headline (what most runs do) by the exact
  sign test with a group-sequential boundary over the planned looks (:mod:`picker.stats.signtest`: exact
  probability of ever crossing at most alpha, as AdaStop's boundaries), and the shares' means by the betting
  confidence sequence (time-uniform: Waudby-Smith & Ramdas 2024; Howard et al., Ann. Statist. 2021).
- A claim whose headline row is decided at a look keeps that look's rows (its verdict is frozen there;
  the row's ``wave`` says which look). A claim still open is *pursued* if agreeing seeds could decide it
  within ``max_seeds`` (its "what would decide it" count); otherwise it is left open.
- The next wave runs only the configurations the pursued claims use (e.g. C3: "differ" k6 pickers), for
  the next seeds. It does not start if it would take the run's planned CPU (the job-cost model of
  :mod:`picker.resources`, the same on every machine, so the waves are too) past ``max_cpu_hours``.
- In a config of two or more tasks (:attr:`picker.config.Config.task_envs`) a claim decided at alpha on a task
  but not at alpha / T is pursued too, while agreeing seeds could take it to alpha / T, the level "on at least
  one task" needs (:func:`picker.stats.claims.across.open_across`; docs/claims-audit.md#across-tasks). With
  member sets (``scenarios.per_seed``) the same holds for a member set's claim, to alpha / S over its family's
  S sets; with tasks and member sets both, a claim stays pursued while either question could gain from it.
- The audit stops when no claim is pursued, at ``max_seeds``, or at the CPU cap: ``waves.csv`` says which.

The Snakemake checkpoint ``audit`` (workflow/rules/audit.smk) runs :func:`picker.stats.audit.audit` after
each wave (``python -m picker audit``, :mod:`picker.audit.cli`) and writes the next wave's files
(``results/audit/wave{w}.json``); the stats stage runs the same function on every wave's results and
writes ``waves.csv`` and the frozen claims.
"""
