# Member sets on AntBulletEnv-v0 (issue 46): the default's design (config/config.yaml) with 3 sub-policy training
# seeds and scenarios.per_seed, so that each seed builds its own similar and differ member set (similar-s0..s2,
# differ-s0..s2), each with its own pickers and baselines; the stats add claims_across_sets and variance_split.
#
# Sized by arithmetic from the default's measured job costs (docs/measurements.md, 2026-12-22: 34.5 min, 4,015
# busy core-s on 2 idle cores), per job: sub-policy 1,127/6 = 188 s; picker 2,001/84 = 23.8 s; baselines_batch
# (a scenario and seed's members and random pickers) 482/8 = 60 s; so one picker seed of one member set at 6 terms
# = 6 x 23.8 + 60 = 203 s.
#   sub-policies: 3 seeds x 3 algos x 2 archs = 18 jobs x 188 s                 =  3,384 core-s
#   first wave:   6 member sets x 4 picker seeds x 203 s                        =  4,872 core-s
#   fixed rest:   stats ~3 x 174, videos 6 sets x 2 x 33, audit, report, config ~ 1,000 core-s
#   first wave's total                                                          ~  9,256 core-s (~1.3 h wall)
#   each later wave: at most 6 sets x 1 seed x 203 s                            <= 1,218 core-s
# The audit's cap is on the job-cost model's planned CPU; the default's measured busy core-s were <= 1.24 x its
# cap (4,015 s against 0.9 h = 3,240 s). A cap of 3.0 model CPU-h is then <= 3.0 x 3,600 x 1.24 = 13,400 core-s,
# i.e. <= 13,400 / 2 cores / 0.97 busy = 6,900 s = ~1.9 h wall on 2 idle cores, about 3 further waves of every
# set (or more waves of the sets whose claims are still open). Measured (docs/measurements.md, 2026-12-25): the
# first wave alone took ~1 h 50 min on 2 cores, well past this arithmetic's ~1.3 h, and decides nothing (the sign
# test needs 5 of 5); the whole run ~2 h 45 min, its audit stopping on its own after waves 0-7 at 2.92 planned
# CPU-h ("no open claim can be decided within audit.max_seeds = 12"), so the cap does not bind.

envs: [AntBulletEnv-v0]
budget: quick
seeds: [0, 1, 2]             # 3 sub-policy training seeds: 3 member sets of each scenario
threads: 1

subpolicies:
  algos: [ppo, trpo, sac]
  archs: [mlp, leaky]
  preset: paper

evaluation:
  episodes: 10
  final_episodes: 10
  seed: 1000000
  final_seed: 2000000

scenarios:
  per_seed: true             # one member set per training seed (picker/scenarios/checks.py)
  similar: {rule: similar, algos: [ppo, trpo]}   # as the default's: SAC stays below the similar floor at this budget
  differ: {rule: differ, fractions: [0.5, 0.275]}

picker:
  seeds: [0, 1, 2, 3]        # every member set's first wave of picker seeds
  curve_seeds: 1
  terms: [1, 3, 6, 9, 12, 15]
  variants:
    paper: {update: paper, observe: current}

audit: {sequential: true, wave: 1, max_seeds: 12, max_cpu_hours: 3.0}

stats:
  confidence: 0.95
  bootstrap_reps: 2000
  seed: 12345
  moving_average: 5
  reference: best_member

report: {videos: true}
