# picker-bench on four locomotion tasks (issue 39): the default's design on AntBulletEnv-v0, HalfCheetahBulletEnv-v0,
# HopperBulletEnv-v0 and Walker2DBulletEnv-v0, each with its own sub-policies and its own "similar" and "differ"
# scenarios (the default's rules), every picking term, the sequential audit, and the claims counted across tasks
# (results/stats/claims_across_tasks.csv) with rliable's aggregates over the four tasks (descriptive).
#   snakemake --cores 2 --configfile config/tasks.yaml
# Sized for about 2 hours on 2 cores: one network (mlp) per algorithm instead of the default's two, the quick budget
# of every spec (envs/<env>.yaml; the three new tasks take the Ant's). Its measured run is in docs/measurements.md.
# A fifth task: a spec in envs/ (docs/adding-an-environment.md) and its name in `envs` below.

envs: [AntBulletEnv-v0, HalfCheetahBulletEnv-v0, HopperBulletEnv-v0, Walker2DBulletEnv-v0]
budget: quick
seeds: [0]
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp]
  preset: paper

evaluation:
  episodes: 10
  final_episodes: 10
  seed: 1000000
  final_seed: 2000000

scenarios:
  # as the default's, PPO and TRPO: SAC's best was the common return on Ant (355) and HalfCheetah (-279), below
  # every other member, so similar was not built there (docs/measurements.md, 2026-12-23); one rule on every task
  similar: {rule: similar, algos: [ppo, trpo]}
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0, 1, 2, 3]
  curve_seeds: 1
  terms: [1, 3, 6, 9, 12, 15]
  variants:
    paper: {update: paper, observe: current}

# the default's audit; its cap (the planning model's CPU, as config/config.yaml's) is the first wave's 2.40 CPU-h
# and room for about two waves of every task (the default: 0.71 and about four waves of its one task)
audit: {sequential: true, wave: 1, max_seeds: 12, max_cpu_hours: 2.9}

stats:
  confidence: 0.95
  bootstrap_reps: 2000
  seed: 12345
  moving_average: 5
  reference: best_member

report: {title: "Picker on four locomotion tasks", videos: true}
