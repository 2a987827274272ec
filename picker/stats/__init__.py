"""Statistics of picker-bench: the paper's numbers, sound intervals, rliable aggregates, tests, claims.

``python -m picker stats`` (:mod:`picker.stats.run`) reads every evaluation output listed in
docs/results-layout.md (or the config's ``external_results``) and writes the tables below to
``results/stats/<table>.csv``, and all of them again in ``results/stats/stats.json``
(``{"metadata": {seeds, confidence, bootstrap_reps, stats_seed, moving_average, reference,
budget, claims_settings, n_runs, files, config_sha256, envs}, "tables": {name: [rows]}}``,
NaN as null). Nothing downstream recomputes a statistic.

Modules: :mod:`.paper` (moving average, selection ratios, normal confidence, t intervals),
:mod:`.aggregate` (rliable), :mod:`.significance` (Welch, Mann-Whitney, Holm, effect sizes),
:mod:`.ingest` (adapters), :mod:`.collect` (finding runs), :mod:`.tables` (every table builder, by the module
of its job), :mod:`.claims` (the claims registry and claims.csv),
:mod:`.evidence` (levels of evidence, the seeds it would take), :mod:`.intervals` (the interval
methods, their assumptions and the n each is valid from).

Conventions
-----------
- **Runs are seeds.** Every interval "across seeds" treats one seed's number as one sample;
  episodes are never runs. With 2 seeds, t intervals use t_{0.975,1} = 12.7 and
  bootstrap intervals over 2 values are at most the range of the two: wide, and said so. With
  one seed, t intervals are NaN (empty in CSV) and bootstrap intervals have zero width.
- ``std`` is always ddof=0 over episodes (as SB3's evaluation and ``final.json``); t intervals
  use ddof=1.
- Empty cells mean "not applicable" (e.g. ``term`` of a sub-policy) or "not computable".
- Every bootstrap is seeded by ``stats.seed`` with ``stats.bootstrap_reps`` resamples and
  ``stats.confidence`` coverage (percentile intervals). rliable draws from the global
  ``np.random``; :func:`.aggregate.seeded_global_rng` seeds it per call and restores the
  caller's state.
- Keys shared by the tables: ``source`` ("pipeline" or an external_results source name),
  ``env``, ``kind`` (subpolicy | external | picker | member | random_picker | random_actions | oracle),
  ``scenario``, ``variant``, ``term`` (picking term k), ``member`` (a scenario member, or the
  external sub-policy's name), ``algo``, ``arch``, ``seed``; ``label`` a unique configuration
  name: "ppo-mlp", "<external name>", "similar/paper/k6", "similar/member-ppo",
  "similar/random/k6", "random-actions".
- **Normalised scores** (aggregates, profiles, efficiency, per (env, scenario)):
  ``(score - random) / (reference - random)``. random = mean over seeds of the random_actions
  baseline's final mean (the env spec's ``reference_scores.random`` if the pipeline has none);
  reference = ``stats.reference``: ``best_member`` (default: the member baseline with the highest
  mean final return over seeds, else the best scenario member's reward) or ``env_spec``
  (the env spec's ``reference_scores.expert``). Without a
  random score the scores stay raw. The ``normalization`` column spells out what was used.
- A run's **score** is its final-evaluation mean return (over ``evaluation.final_episodes``
  episodes), or its last curve point's mean when it has no final evaluation.

Tables
------
episodes.csv
    One row per evaluated episode: keys, ``phase`` (curve | final), ``step`` (training env
    steps at the evaluation; empty for final), ``eval_index``, ``episode`` (0-based within the
    evaluation), ``return``, ``length``. Sources with only mean/std per point (original Picker
    CSVs) have no rows here.
evaluations.csv
    One row per evaluation point (curve) or final evaluation: keys, ``phase``, ``step``,
    ``eval_index``, ``mean``, ``std`` (over that evaluation's episodes), ``n_episodes``. The tidy
    schema every ingest adapter produces.
runs.csv
    One row per run (configuration x seed): ``final_mean``, ``final_std``, ``final_episodes``
    (final evaluation, over episodes), ``last_curve_mean``, ``last_curve_std`` (the last curve
    point, over its episodes), plus ``source``.
curves.csv
    Per (configuration, step): ``n_seeds`` with a point at that step; ``mean`` = mean over seeds
    of each seed's per-point episode mean; ``ci_low``/``ci_high`` = t interval across seeds (NaN
    for one seed); ``*_ma`` = trailing moving average of those three over curve points with window
    ``stats.moving_average`` (as the paper's figures): point i averages points
    max(0, i - w + 1) .. i, so the first w - 1 points average what exists so far.
selection_summary.csv
    Per picker configuration, ``phase`` and ``member``: ``phase`` train = the last cumulative
    training block (all of training, as the paper's Figure 4), eval = summed over all curve
    evaluations, final = the final evaluation. ``env_steps_mean`` = mean over seeds of the
    member's environment steps; ``share_mean`` = mean over seeds of the member's share of that
    phase's env steps; ``share_ci_*`` = betting interval across seeds (a share lies in [0, 1]; valid at
    every n, Waudby-Smith & Ramdas 2024; :mod:`.intervals`); ``n_seeds``.
selections.csv
    Every row of every picker's selections.csv (and external selection counts, phase train),
    with ``seed`` and ``share`` = env_steps / all members' env_steps of the same (phase, step).
figure6.csv
    Per picker configuration. Paper-style columns, from the LAST CURVE POINT as the paper did:
    ``final_reward`` = mean over seeds of the last point's mean, ``std`` = the pooled std of all
    seeds' last-point episodes (sqrt(mean of the per-seed variances + variance of the per-seed
    means), ddof=0; the plain std for one seed); ``threshold_min/avg/max`` = min, average, max of
    the scenario members' rewards (scenario json ``members[].mean``; else member baselines);
    ``conf_*`` = the paper's 1 - Phi((threshold - final_reward) / std): the chance that ONE
    episode beats the threshold. Sound columns, from the FINAL EVALUATION: ``mean`` over all seeds'
    final episodes; ``t_ci_low/high`` = t interval over those episodes (within-run noise only);
    ``p_mean_gt_*`` = F_t((mean - threshold) / (s / sqrt(n))), the one-sided t confidence that
    the mean exceeds the threshold (over episodes); ``seed_boot_low/high`` = percentile bootstrap
    over seeds of the seeds' final means (the across-run uncertainty); ``n_episodes``, ``n_seeds``.
aggregates.csv
    Per (env, scenario, label) of the kinds picker, member, random_picker: rliable ``metric`` iqm |
    median | mean | optimality_gap (gamma 1) of normalised scores over runs (seeds, one task),
    ``estimate`` with a stratified-bootstrap interval ``ci_low/high``, ``n_runs``, ``normalization``.
improvement.csv
    Per picker / random-picker configuration: rliable probability of improvement P(X > Y) over
    the best member baseline (``baseline`` label): the chance that a random seed of X scores
    above a random seed of Y (ties 1/2), interval from the stratified independent bootstrap of
    seeds; ``n_a``, ``n_b`` seeds.
profiles.csv
    rliable performance profiles (score distributions): ``fraction`` of runs with normalised
    score above ``tau``, on ``stats.profile_points`` thresholds from min(0, lowest score) to
    max(1, highest score) of the scenario; bootstrap interval over seeds.
efficiency.csv
    Sample-efficiency curves of picker configurations: IQM over seeds of the normalised per-point
    mean at each ``step`` the seeds share (at most ``stats.efficiency_points``, evenly spaced,
    first and last included), interval from resampling whole seeds' curves.
tests.csv
    Each picker configuration against the best member baseline, on the seeds' final means:
    ``test`` welch_t (Welch's t test; ``effect`` = mean difference, ``effect_ci_*`` its Welch
    interval, ``effect_size`` = Hedges' g) and mann_whitney_u (``statistic`` = U, exact p for small
    samples; ``effect`` = U / (n_a n_b) = P(a > b), ``effect_ci_*`` a bootstrap interval of it,
    ``effect_size`` = rank-biserial 2P - 1). ``p_value`` two-sided; ``p_holm`` Holm-Bonferroni
    over the picking terms of one (env, scenario, variant, baseline, test). With 2 vs 2 seeds the
    smallest possible Mann-Whitney p is 1/3: it cannot reject at 5%.
claims.csv
    One row per paper claim, (env, scenario, variant) it applies to, ``level`` of evidence, ``quantity``
    measured and ``role`` (:mod:`.claims`, :mod:`.signtest`, :mod:`.intervals`): ``claim_id``, ``claim`` (the
    paper's words), ``question`` (what the row asks of runs, in words: "most runs within +-20% of the
    sub-policies' average reward, at every term"), ``measurement`` and ``ci_low/high`` (typical rows: the
    fraction of runs beyond the bound and the sign test's one-sided Clopper-Pearson bounds, lower > 0.5 exactly
    when supported; mean rows: the mean and its interval, none for returns), ``mean`` (the estimate: the mean of
    the quantity, beside the fraction), ``verdict``, ``detail`` (how it was measured), ``env``, ``variant``,
    ``level`` ("across runs": one number per seed; "within run": the final evaluation's episodes, or a
    curve-only source's last point from its mean, std and n; it says nothing about seed-to-seed variation),
    ``quantity`` (final return | last curve point return | greedy share | training share, with ", typical
    run" on the rows that count runs beyond the bound), ``n`` and ``unit`` (seeds or episodes; over parts, the
    smallest), ``role`` (typical: what most runs do, the headline's row, over all the claim's parts; claim: the
    mean as an estimate over all parts; part: one term or comparison of either, a row of its own when a claim
    has several), ``part`` (the part that decided the verdict), ``method`` and ``assumes`` (sign test (exact)
    or its group-sequential form for typical rows; betting CI / CS or Hoeffding for the mean of shares; "no
    valid interval for the mean" for returns), ``bound_kind`` / ``bound_low`` / ``bound_high`` (the bound the
    shown interval is judged against: 0.5 for typical rows), ``headline`` (the typical row across runs where
    every configuration has >= 2 seeds, else within run; for C2/C3 the greedy share where the source has one),
    ``n_needed`` and ``needed`` (beside an open verdict: the seeds or episodes at which agreeing ones would
    decide it, "+2 agreeing seeds (beyond the bound) would decide it: supported at 5"; "train longer (the curve
    still rises ...)" when a return claim's picker curves still rise over the last 20% of training; or why no
    affordable number, up to ``stats.claims.affordable_seeds`` / ``affordable_episodes``, would). Verdict rule:
    the sign test, one-sided at alpha = 1 - confidence each way; a claim over several parts is supported only
    if every part is, not supported if any part is at alpha / parts. ``configurations``: how many
    configurations (pickers, baselines) the claim is computed from; the seconds one more seed of them costs
    are in claim_cost.csv.
    The claims, one entry each in :mod:`.claims.registry` (the settings named are ``stats.claims``'s):
    C1 picker within +-``within`` of its sub-policies: per term 1 + (score - base) / |base| with base =
    average member reward, bounds [1 - within, 1 + within]. C2 term 1 picks nearly evenly: each run's largest
    share <= 1/M + ``even_tolerance``. C3 (differ scenarios) term 6 share of the best member (by scenario
    reward) > ``greedy_share``. Shares: of the final greedy evaluation's env steps (within run: each episode's share
    is one sample, from final.json ``episode_selections``) and of all training env steps (the paper's Figure 4
    quantity; within run it has no interval, consecutive training decisions being correlated). C4 (similar
    scenarios) each term in ``synergy_terms``: the picker minus the best member baseline of the same
    seed, on the same episodes (paired), > 0; or minus the best member's reward (a constant) without baselines.
    C5 too long a term hurts: per seed, its runs of terms > ``long_term`` minus its runs of terms in
    ``synergy_terms`` (paired by seed), < 0. C6 (switching scenarios) every term: the picker minus each member
    alone and minus ``oracle_share`` x the oracle, > 0. C7 (switching scenarios) an observe-current variant
    minus its observe-reset twin of the same update, > 0. C8 (synergy scenarios) every term: the picker minus
    each member alone, > 0.
    ``wave``: the look of the claims audit the row comes from (picker/audit/: 0 for a fixed design; in a
    sequential audit the look that decided the claim, or at which it was no longer pursued, or the last).
    In a sequential audit (config ``audit.sequential``) the typical rows' sign test is group-sequential (an
    exact boundary over the planned looks: ``sign test (exact, group-sequential)``), the shares' means get the
    betting confidence sequence (``betting CS``), and Hoeffding splits alpha among the planned looks.
claim_cost.csv
    Per claim (``claim_id``, ``env``, ``scenario``, ``variant``): ``configurations`` and ``seed_cost_seconds``,
    the seconds one more seed of them costs (a picker's training + final evaluation from its summary.json,
    mean over its runs; an added seed runs no curve evaluations; a baseline's final evaluation estimated as
    the pickers'). A timing, so kept out of claims.csv, whose bytes depend on the results alone.
waves.csv
    One row per look of the claims audit (picker/stats/audit.py; one row for a fixed design): ``wave``,
    ``n_seeds`` and ``seeds`` (the first n picker seeds, in order), ``new_seeds`` and ``runs`` (the picker and
    baseline runs the wave added), ``planned_cpu_seconds`` / ``planned_cpu_total`` (the job-cost model's
    CPU-seconds of the wave and of the run so far, the first wave with its sub-policies: the same on every
    machine, which is what keeps the waves reproducible), ``decided`` / ``open`` / ``pursued`` (claims as
    "C3 env/scenario/variant", "; "-separated: decided at this look; still open; open and decidable within
    ``audit.max_seeds``), ``next_configurations`` / ``next_cpu_seconds`` (what the next wave runs), and
    ``stop`` (why the audit stopped here; empty while it goes on).
scenario_checks.csv
    One row per scenario record (:mod:`.scenario_checks`): ``env``, ``scenario``, ``rule``, ``target`` (the common
    return of similar, the lead's of differ), ``built`` (whether the members are split as the rule means),
    ``distance`` (in units of |target|: the farthest member's of similar, the nearest non-lead member's of differ),
    ``threshold`` (``stats.claims.split_distance``), ``random_return`` (the task's random-actions mean over the
    first look's seeds), ``best_return`` (its best checkpoint evaluation), ``floor`` (``stats.claims.floor``) and
    ``floor_return`` (random + floor x (best - random): what a similar member and a differ lead must reach; empty
    when unchecked), ``reason`` (why not built; empty when built). A scenario that is not built has no claims.csv
    rows; its runs are in every other table.
timeline.csv
    Who acts when, in the traced final episodes (the pickers' trace.npz, ``evaluation.trace_episodes`` of them) of
    each picker configuration's first picker seed: one row per segment of an episode in which one ``member``
    acted under one ``condition`` (-1 where the env reports none): env steps ``start`` (inclusive) to ``end``
    (exclusive), the ``decisions`` begun in it and the ``reward`` it collected. A record, not a statistic.
timeline_q.csv
    The same episodes' Q-values: one row per decision (``step``, the env step it began at) and ``member``, with
    ``q``, the greedy chooser's value of picking that member there.
claim_sequence.csv
    The across-runs claim and typical rows of claims.csv recomputed on the first n picker seeds, for
    n = 2 .. all (``n_seeds``, ``seeds``): seeds taken in order, never chosen. Each row's interval is its
    method's interval at that n (in a sequential audit the sequential one), so the table pictures how the
    evidence accumulated; the verdicts are claims.csv's.
paper.csv
    The paper's own numbers: ``figure`` (4, 5, 6), ``scenario``, ``term``, ``member``,
    ``quantity`` (subpolicy_reward, env_steps, share, final_reward, std, conf_min/avg/max; shares
    and confidences as fractions), ``value`` as printed, ``recomputed`` = our recomputation where
    possible (shares from the counts; Figure 6 confidences from the printed mean and std; these
    match the printed percent except term 3 min, 64.50% printed 64%, within the rounding of the
    printed mean 1024.3).
imports.csv
    One row per imported (external) sub-policy, ``results/{env}/external/{name}/summary.json``, sorted by
    (env, name); header only when there is none. ``env``, ``name``, ``algo``, ``source`` (the zip or zoo
    folder it came from), ``source_sha256`` (of the model zip), ``sb3_version`` (SB3 version that saved the
    source; empty if unknown), ``measured_mean``/``measured_std`` = the re-evaluation's mean and std (ddof=0)
    over its ``episodes`` deterministic episodes (the summary's ``final`` and ``eval_episodes``),
    ``expected_return`` and ``tolerance`` (absolute, return units) as configured, ``within_tolerance`` =
    ``|measured_mean - expected_return| <= tolerance`` as the import stage decided it (empty without an
    expected return). Values are the summaries' own; a summary whose verdict contradicts its numbers is
    refused.

Across tasks (only when the config's claims run on >= 2 envs, ``Config.task_envs``; a single-env run writes none)
------------------------------------------------------------------------------------------------------------------
claims_across_tasks.csv
    One row per (``claim_id``, ``scenario``, ``variant``) over the task envs (:mod:`.claims.across`): ``n_tasks``
    (T, the tasks that have the scenario), ``supported`` / ``not_supported`` / ``inconclusive`` (tasks whose
    claims.csv headline says so, each at alpha), ``absent`` (configured tasks without the scenario: not tested,
    not failures), ``tasks`` ("env: verdict; ..."), ``headline`` ("C3 differ/paper: supported on 3 of 4 tasks, not
    supported on 1"), ``every_task`` (supported only if every task is: intersection-union, no correction; not
    supported if some task is at alpha / T), ``at_least_one_task`` (supported if some task is at alpha / T:
    Bonferroni, each task's sign test recomputed from the counts its rows carry; not supported only if every task
    is), ``supported_corrected`` (tasks supported at alpha / T), ``alpha``, ``false_supports_bound`` (T alpha: the
    expected number of tasks wrongly "supported" in the count, at most), ``method``, ``assumes``, ``detail``
    (which tasks carry no exact counts: within-run headlines, taken as inconclusive at alpha / T). Error rates:
    tests/stats/test_across_tasks.py.
aggregates_across_tasks.csv, improvement_across_tasks.csv, profiles_across_tasks.csv
    rliable over (runs x tasks) matrices of normalised scores (:mod:`.rliable_tasks`), per scenario run on >= 2
    tasks: the picker per variant and term, ``<scenario>/best-member`` (each task's best member baseline) and the
    random picker per term; runs = the seeds a configuration has on every task (``seeds``, ``n_runs``; ``tasks``,
    ``n_tasks``). Aggregates: iqm | median | mean | optimality_gap with the stratified bootstrap; improvement:
    each picker term over the best member and over the random picker at its term; profiles as profiles.csv.
    ``status`` on every row: "descriptive: percentile bootstrap, coverage untested at n runs x T tasks; decides
    nothing".

Across member sets (only with config ``scenarios.per_seed``: ``Config.member_sets``; otherwise none is written)
------------------------------------------------------------------------------------------------------------------
claims_across_sets.csv
    One row per (``claim_id``, ``env``, ``scenario`` (the family: ``similar`` for ``similar-s0``, ``similar-s1``,
    ...), ``variant``) over the family's member sets on that env (:func:`.claims.across.across_sets_table`): the
    columns of claims_across_tasks.csv with ``task`` read as ``set`` (``n_sets`` = S, ``sets``, ``every_set``,
    ``at_least_one_set``) and the same three questions, each set a stratum: on every set (intersection-union, each
    at alpha), on at least one (alpha / S), k of S (at most S alpha wrongly supported). A set not built is absent.
claims_across_tasks_sets.csv
    Only with both (>= 2 task envs and ``scenarios.per_seed``). One row per (``claim_id``, ``scenario`` family,
    ``variant``) over the T tasks x the family's S_t member sets on each, the sets nested within a task
    (:func:`.claims.across.across_tasks_sets_table`): the strata are the N (task, member set) pairs with a headline
    (``n_task_sets`` = N, ``task_sets`` "env/set: verdict; ...", ``supported`` / ``not_supported`` /
    ``inconclusive`` / ``absent`` pairs), ``every_task_set`` (on every task, on every member set: intersection-union
    over the N pairs, each at alpha; not supported if some pair is at alpha / N), ``at_least_one_task_set``
    (supported if some pair is at alpha / N: Bonferroni over every pair; not supported only if every pair is),
    ``supported_corrected`` (pairs supported at alpha / N), ``false_supports_bound`` (N alpha); per task
    ``per_task`` (claims_across_sets' two verdicts over its own sets), ``n_tasks`` (T, the tasks with a pair),
    ``absent_tasks`` (tasks with none: named in ``per_task`` and the ``headline``), ``every_set_tasks`` (k of T tasks
    on which every member set is supported, each at alpha: a count) and ``every_set_tasks_bound`` (T alpha);
    ``method``, ``assumes``, ``detail``. With both, claims_across_tasks.csv keeps a row per member set across tasks
    but its ``headline`` and ``detail`` say it pairs the tasks' sets by training seed only, not one stratum.
aggregates_across_sets.csv, improvement_across_sets.csv, profiles_across_sets.csv
    rliable over (picker seeds x member sets) matrices of normalised scores (:mod:`.rliable_tasks`), per (``env``,
    ``scenario`` family) with >= 2 member sets built on the env: the columns of the across-task tables with ``task``
    read as ``set`` (``n_sets`` = S, ``sets``: the sets used), the labels named by the family (``similar/paper/k6``,
    ``similar/best-member``: each set's own best member baseline, ``similar/random/k6``). Each set normalised by
    its own best member and the env's random actions; a set not built or without a normalisation, a configuration
    missing on a set and a picker seed missing on one are left out, and ``normalization`` names each. The
    stratified bootstrap resamples picker seeds within each set. ``status`` on every row: "descriptive: percentile
    bootstrap, coverage untested at n picker seeds x S member sets; decides nothing".
variance_split.csv
    One row per (``env``, ``family``, ``variant``, ``term``) (:mod:`.variance`): the pickers' final returns (one a
    picker seed) split by a one-way random-effects ANOVA into ``between`` (member sets; ``between_raw`` before
    truncation at 0, ``truncated``) and ``within`` (picker seeds of a set), ``icc`` with Searle's F interval
    ``icc_low``/``icc_high`` (normal effects; exact for equal seeds a set), ``n0`` (unequal seeds a set),
    ``f_p_value`` (F test of no between-set variance), ``note`` (why a number is NaN or truncated), and where extra
    compute goes: ``set_cost`` (a member set's sub-policy training in picker seeds, the job-cost model), ``n_opt``
    (Cochran's optimal seeds a set) and ``advice``.

External results
----------------
``external_results: {only: false, runs: [...], scenarios: [...]}`` in the config. Each run entry:
``format`` (npz: SB3 / zoo evaluations.npz; tidy_csv: our evaluations.csv; picker_curve: the
original code's ``index,mean,std``; picker_selections: its header + one row of counts;
final_json), ``path``, ``env``, ``kind`` and the keys that apply (scenario, variant, term,
member, algo, arch, seed, source, label; picker_curve: steps_per_index = 1000, episodes_per_point
= 5). Entries with the same keys form one run (e.g. a curve and its selection counts). Scenario
entries give member rewards (thresholds): ``{env, name, rule, members: {ppo: 996, ...}}``.
With ``only: true`` the stats (and report) run on these alone. Example::

    external_results:
      only: true
      scenarios: [{env: AntBulletEnv-v0, name: similar, rule: similar, members: {ppo: 996, trpo: 963, sac: 983}}]
      runs:
        - {format: picker_curve, path: data/picker/similar_k6.csv, env: AntBulletEnv-v0, kind: picker,
           scenario: similar, variant: original, term: 6, source: picker-original}
        - {format: picker_selections, path: data/picker/similar_k6_sel.csv, env: AntBulletEnv-v0,
           kind: picker, scenario: similar, variant: original, term: 6, source: picker-original}
"""
