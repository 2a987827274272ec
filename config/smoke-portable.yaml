# Smoke configuration of portable reproducibility (CI: tests/portable/run.sh runs it under emulated CPU levels).
# Pendulum-v1 and tiny budgets: the numbers mean nothing. Three sub-policies (SAC's updates are where the CPU's
# kernels differ most), one scenario and one picker: the jobs up to the pickers, in about a minute on 2 cores.

envs: [Pendulum-v1]
budget: smoke
seeds: [0]
threads: 1
reproducibility: portable

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp]
  preset: paper

evaluation:
  episodes: 3
  final_episodes: 3
  seed: 1000000
  final_seed: 2000000

scenarios:
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0]
  terms: [6]
  curve_seeds: 1
  variants:
    paper: {update: paper, observe: current}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345

report: {}
