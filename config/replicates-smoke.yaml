# Smoke configuration of member sets (issue 46): scenarios.per_seed on Pendulum-v1 with tiny budgets; the numbers
# mean nothing. Each sub-policy training seed (0, 1) builds its own member set of each scenario (similar-s0,
# similar-s1, differ-s0, differ-s1), with its own pickers and baselines at term 6 and picker seeds 0-1; the stats add
# claims_across_sets and variance_split, the report its "Across member sets" section and board lines.
# tests/replicates/smoke.sh runs it on a copy of a finished config/smoke.yaml run: the sub-policy jobs below are
# exactly that config's mlp ones (same budget, algos, evaluation and threads), so none is left to run.

envs: [Pendulum-v1]
budget: smoke
seeds: [0, 1]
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
  per_seed: true
  similar: {rule: similar}
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0, 1]
  terms: [6]
  curve_seeds: 1
  variants:
    paper: {update: paper, observe: current}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345
  moving_average: 5
  reference: best_member
  # as config/smoke-sequential.yaml: the smoke's untrained members stand at random actions and PPO and TRPO return
  # the same, so the split and floor checks would build no member set and leave no claim to ask
  claims: {split_distance: null, floor: null}

report: {}
