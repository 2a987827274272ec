# Smoke version of the multi-task config (issue 39) for CI: every rule over two tiny locomotion tasks, each with
# its own sub-policies and its own "similar" and "differ" scenarios, and the sequential audit; the numbers mean
# nothing. Hopper and Walker2D: short episodes while the sub-policies are untrained (they fall).
#   snakemake --cores 2 --configfile config/tasks-smoke.yaml

envs: [HopperBulletEnv-v0, Walker2DBulletEnv-v0]
budget: smoke
seeds: [0]
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp]
  preset: paper

evaluation:
  episodes: 2
  final_episodes: 3
  seed: 1000000
  final_seed: 2000000

scenarios:
  similar: {rule: similar}
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0, 1]
  terms: [1, 6]
  curve_seeds: 1
  variants:
    paper: {update: paper, observe: current}

audit: {sequential: true, wave: 1, max_seeds: 4, max_cpu_hours: 2.0}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345

report: {title: "Picker smoke on two locomotion tasks", videos: true, video_steps: 100}   # a video a task and term
