# The paper's pickers on the paper's own sub-policies (issue 15): no sub-policy is trained.
# The checkpoints are the ones the paper's code loads, from its public repository
# yourlucky/Picker-Hierarchical-RL at commit 56cb90afd210671ba39baf398ee60d89105ec5bd (folder
# 1.sub_policy/), fetched by the DAG's imports_fetch jobs into external.cache and verified by
# sha256 before anything parses them. The first run needs network access; every later run uses the
# verified cached copies (a run with the network off succeeds).
#   snakemake --cores 2 --configfile config/paper-checkpoints.yaml
#
# Scenarios as the paper's picker script (picker_train_test.py) builds them, with the returns it
# quotes (its 5-episode evaluations) as expected_return; the import re-evaluates every checkpoint
# and the report flags one that lands more than `tolerance` away.
# Cost: 2 scenarios x 6 terms x 2 variants x 5 picker seeds = 120 pickers of 500k environment steps
# (~0.7 CPU-hour each, docs/cluster.md), about 90 CPU-hours with the baselines: a cluster run.

envs: [AntBulletEnv-v0]
budget: paper
seeds: [0]                   # sub-policy seeds: none are trained
threads: 1

subpolicies:
  algos: []                  # train nothing
  archs: []

evaluation:
  episodes: 10
  final_episodes: 100
  seed: 1000000
  final_seed: 2000000

external:
  tolerance: 400             # paper numbers are 5-episode means on the old gym AntBulletEnv-v0
  sha256_policy: require     # every url needs its sha256, except the two entries marked below
  # cache: ~/.cache/picker-bench   # where downloads and trust-on-first-use records live (the default)
  subpolicies:
    # --- "differ" (skewed): PPO/mlp 2024, TRPO/ac 1000, SAC/ac 557 ---
    - name: ppo-mlp-30
      algo: ppo
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/PPO/mlp/ppo_Mlp%2B30.zip
      sha256: 7718c988fb00a4654caaaef3f98fe4ffd619afebd25f1aec453ce00d5992dc26
      expected_return: 2024
    - name: trpo-ac-40
      algo: trpo
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/TRPO/ac/trpo_Mlp_vp%2B40.zip
      sha256: aa6e39b633db0a46f0f286d7f5f15fcff7632e6eedfef76d221cc77f22d1f0d7
      expected_return: 1000
    - name: sac-ac-20
      algo: sac
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/SAC/ac/sac_ac%2B20.zip
      # TRUST ON FIRST USE: this file's sha256 is not known here. The first fetch records the hash it
      # sees (<cache>/url/.../trust.json, and results/external-sources/sac-ac-20.json) and refuses any
      # other file afterwards; pin it here (`sha256: <hash>`, then drop sha256_policy) once checked.
      sha256_policy: trust-on-first-use
      expected_return: 557
    # --- "similar" (evenly matched): PPO/ac 996, TRPO/mlp 963, SAC/ac 983 ---
    - name: ppo-ac-38
      algo: ppo
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/PPO/ac/ppo_ac%2B38.zip
      sha256: bf32cda510e9f206451518c1879f632838695a149398e06ce15dea89b956c33e
      expected_return: 996
    - name: trpo-mlp-16
      algo: trpo
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/TRPO/mlp/trpo_Mlp%2B16.zip
      sha256: b26d95469f7bd218a4c75e726890cd1e278a3ce9cde8fcd4445487fce16795c0
      expected_return: 963
    - name: sac-ac-50
      algo: sac
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/SAC/ac/sac_ac%2B50.zip
      # TRUST ON FIRST USE, as sac-ac-20 above: pin the recorded sha256 here once checked.
      sha256_policy: trust-on-first-use
      expected_return: 983
    # --- in no scenario: the paper's SAC/mlp checkpoint, pinned; imported and re-evaluated only ---
    - name: sac-mlp-50
      algo: sac
      env: AntBulletEnv-v0
      url: https://raw.githubusercontent.com/yourlucky/Picker-Hierarchical-RL/56cb90afd210671ba39baf398ee60d89105ec5bd/1.sub_policy/SAC/mlp/sac_Mlp%2B50.zip
      sha256: d2686cf70fecee8f7dcdf5bd45b4ce5356895e5e48d2a976c2105ad939006084

scenarios:                   # member order is the paper's action order: PPO, TRPO, SAC
  # role: the paper's scenario each stands for, so that the claims audit judges C2-C4 on it
  differ: {rule: fixed, role: differ, members: [ppo-mlp-30, trpo-ac-40, sac-ac-20]}
  similar: {rule: fixed, role: similar, members: [ppo-ac-38, trpo-mlp-16, sac-ac-50]}

picker:
  terms: [1, 3, 6, 9, 12, 15]  # the paper's picking terms
  seeds: [0, 1, 2, 3, 4]
  variants:
    paper: {update: paper, observe: current}
    original: {update: paper, observe: reset}   # the paper's code: the Q-network sees the episode's first observation

# the claims audit: seeds 0-4 are the first wave, then one seed a wave, in order, of what a still-open claim needs,
# decided by the exact sign test, group-sequential over the looks 5, 6, ..., 12 (a one-part claim at 5 of 5, C4 at
# 6 of 6, C1 at 7 of 7). The job-cost model plans the first wave at ~45 CPU-h; one more seed costs per claim 0.24
# (C3) to 1.58 CPU-h (C1) for each scenario and variant, ~6.3 CPU-h for every open claim at once
# (tools/scale_estimate.py), so the cap leaves room for about four waves of everything: 9 seeds.
audit: {sequential: true, wave: 1, max_seeds: 12, max_cpu_hours: 70}

stats:
  confidence: 0.95
  bootstrap_reps: 10000
  seed: 12345
  moving_average: 5
  reference: best_member

report:
  title: "The Picker on the paper's own sub-policies"
