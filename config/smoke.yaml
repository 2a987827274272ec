# Smoke configuration for CI: every rule of the DAG with tiny budgets, in a few minutes.
# Pendulum-v1 keeps episodes short (200 steps); the numbers mean nothing.

envs: [Pendulum-v1]
budget: smoke
seeds: [0, 1]
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp, leaky]
  preset: paper

evaluation:
  episodes: 3
  final_episodes: 5
  seed: 1000000
  final_seed: 2000000

scenarios:
  similar: {rule: similar}
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  terms: [1, 6]
  curve_seeds: 1             # seed 1 runs without curve evaluations (the final evaluation only)
  variants:
    paper: {update: paper, observe: current}
    smdp: {update: smdp, observe: current}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345
  moving_average: 5          # trailing window over curve points (shrinking at the start)
  reference: best_member     # normalisation reference: best_member | env_spec (envs/<env>.yaml reference_scores)

# external_results: {only: true, runs: [...], scenarios: [...]}  re-analyses published results; see picker/stats/__init__.py

report: {}                   # title: "..." overrides "Picker reproduction on <envs>"; videos: true adds the videos target (results/report/videos/)
