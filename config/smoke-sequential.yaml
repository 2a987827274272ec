# Smoke configuration of the sequential claims audit (CI: tests/cluster/ci.sh runs it locally and on SLURM).
# Pendulum-v1 and tiny budgets: the numbers mean nothing. Picker seeds 0-1 are the first wave; the audit then
# adds one seed per wave, in order, of only what a still-open claim needs, up to 5 seeds (picker/audit/plan.py).
# C2's tolerance is widened (stats.claims.even_tolerance) so that it can be decided within the smoke's 5 seeds,
# which exercises a verdict frozen at the wave that decided it: the sign test over the looks 2-5 decides a one-part
# claim only at 5 of 5 seeds (C2 supported, C3 not supported at wave 3, measured); C1 (2 terms) cannot be decided.

envs: [Pendulum-v1]
budget: smoke
seeds: [0]
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp]
  preset: paper

evaluation:
  episodes: 3
  final_episodes: 5
  seed: 1000000
  final_seed: 2000000

scenarios:
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0, 1]
  terms: [1, 6]
  curve_seeds: 1
  variants:
    paper: {update: paper, observe: current}

audit: {sequential: true, wave: 1, max_seeds: 5, max_cpu_hours: 2.0}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345
  # split_distance null: the smoke's untrained PPO and TRPO return the same, so its differ scenario would not be
  # built (scenario_checks.csv) and no claim would be left for the audit to pursue; the smoke exercises the audit
  # floor null too: its untrained members stand at the level of random actions, which the floor would refuse
  claims: {even_tolerance: 0.6, split_distance: null, floor: null}

report: {}
