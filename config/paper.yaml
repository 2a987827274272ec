# Paper scale: 1M steps per sub-policy, ~500k environment steps per picker, 5 seeds,
# every picking term, and the original code's variants beside the correct one.
# Estimated CPU-hours: docs/cluster.md (python tools/scale_estimate.py).

envs: [AntBulletEnv-v0]
budget: paper
seeds: [0, 1, 2, 3, 4]
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp, leaky]
  preset: paper

evaluation:
  episodes: 10
  final_episodes: 100
  seed: 1000000
  final_seed: 2000000

scenarios:
  similar: {rule: similar}
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  terms: [1, 3, 6, 9, 12, 15]
  variants:
    paper: {update: paper, observe: current}
    smdp: {update: smdp, observe: current}
    original: {update: paper, observe: reset}

# the claims audit: seeds 0-4 are the first wave, then one seed a wave, in order, of what a still-open claim needs.
# Each headline (what most runs do) is decided by the exact sign test, group-sequential over the looks 5, 6, ..., 12:
# a one-part claim at 5 agreeing seeds of 5, C4 (3 terms) against the claim at 6 of 6, C1 (6 terms) at 7 of 7.
# The first wave is ~95 CPU-h (docs/cluster.md); one more seed costs per claim 0.24 (C3) to 1.58 CPU-h (C1, every
# term) for each scenario and variant, ~9.5 CPU-h for every open claim at once (tools/scale_estimate.py), so the cap
# leaves room for three to four waves of everything: 8 or 9 seeds.
audit: {sequential: true, wave: 1, max_seeds: 12, max_cpu_hours: 130}

stats:
  confidence: 0.95
  bootstrap_reps: 10000
  seed: 12345
  moving_average: 5          # trailing window over curve points (shrinking at the start)
  reference: best_member     # normalisation reference: best_member | env_spec (envs/<env>.yaml reference_scores)

# external_results: {only: true, runs: [...], scenarios: [...]}  re-analyses published results; see picker/stats/__init__.py

report: {}                   # title: "..." overrides "Picker reproduction on <envs>"; outputs in results/report/
