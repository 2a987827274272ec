# picker-bench default configuration: a quick but complete run of the whole DAG
# (every algorithm, both networks, every picking term, a sequential claims audit), sized for about 45 minutes on
# 2 cores. Its measured runs (wall time, CPU time, jobs, what they decided) are in docs/measurements.md.
# Budgets (steps per sub-policy / picker) are named in each env spec: envs/<env>.yaml -> budgets.quick.
# The claims are about picker runs, so the compute left
# after the sub-policies goes to picker seeds (4) rather than to final episodes (10, was 50) or sub-policy seeds.

envs: [AntBulletEnv-v0]
budget: quick                # smoke | quick | paper, looked up in every env spec
seeds: [0]                   # training seeds of the sub-policies (Figure 2's runs: one per algorithm and network, as the paper's)
threads: 1                   # torch threads per job; run jobs in parallel instead

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp, leaky]        # mlp: SB3's MlpPolicy; leaky: the paper's LeakyReLU shared-trunk network
  preset: paper              # hyperparameter preset in the env spec: paper (SB3 defaults) | zoo

evaluation:
  episodes: 10               # deterministic episodes per checkpoint and per picker curve point
  final_episodes: 10         # final evaluation of every picker and baseline (the within-run evidence)
  seed: 1000000              # reset seed of every curve evaluation's first episode (same episodes at every point)
  final_seed: 2000000        # final evaluation of run seed s starts at final_seed + 1000 * s

scenarios:
  # one checkpoint per algo near a common return, from PPO and TRPO: SAC stays below the similar floor at every
  # budget the default can pay (docs/measurements.md, 2026-12-24), so the scenario departs from the paper's three
  # members, and the report says so
  similar: {rule: similar, algos: [ppo, trpo]}
  differ: {rule: differ, fractions: [0.5, 0.275]} # best of one algo, others near these fractions of it

picker:
  seeds: [0, 1, 2, 3]        # run seeds of the pickers and their baselines: the runs of every claim across runs
  curve_seeds: 1             # only seed 0 gets curve evaluations (Figs 3, 5: one run per term, as the paper's); every seed gets the final one
  terms: [1, 3, 6, 9, 12, 15]
  variants:
    paper: {update: paper, observe: current}

# the claims audit: picker.seeds is the first wave; then one seed per wave, in order, of only what a still-open
# claim needs, until every claim is decided, none can be within max_seeds, or the next wave would take the planned
# CPU (the job-cost model, the same on every machine) past max_cpu_hours. Each headline asks what most runs do and is
# decided by the exact sign test, group-sequential over these looks (4, 5, ..., 12 seeds): a one-part claim decides
# at 5 agreeing seeds of 5, C4 (3 terms) against the claim at 6 of 6, C1 (6 terms) at 7 of 7. The first wave plans
# 0.71 CPU-h and a wave of one seed ~0.04 (the model reads ~1.6x low on an AMD EPYC), so the cap leaves room for
# about four waves: seeds 4-7.
audit: {sequential: true, wave: 1, max_seeds: 12, max_cpu_hours: 0.9}

stats:
  confidence: 0.95
  bootstrap_reps: 2000
  seed: 12345
  moving_average: 5          # trailing window over curve points (shrinking at the start)
  reference: best_member     # normalisation reference: best_member | env_spec (envs/<env>.yaml reference_scores)

# external_results: {only: true, runs: [...], scenarios: [...]}  re-analyses published results; see picker/stats/__init__.py

report: {videos: true}        # the videos target in the run (issue 22): seed 0's pickers at the smallest and middle term; title: "..." overrides "Picker reproduction on <envs>"
