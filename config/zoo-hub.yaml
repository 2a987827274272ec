# Pickers over rl-baselines3-zoo's AntBulletEnv-v0 agents on the Hugging Face Hub (issue 15), one per
# algorithm the project supports; no sub-policy is trained. The imports_fetch jobs download each repo's
# <repo name>.zip, config.yml and (where config.yml normalises observations) vec_normalize.pkl with
# huggingface_hub into its own cache (HF_HUB_CACHE), at the pinned commit; the import reads them as a
# zoo run folder (TimeFeatureWrapper and VecNormalize statistics from config.yml, the pickle through
# the restricted unpickler). Once cached, runs need no network (HF_HUB_OFFLINE=1 works).
#   snakemake --cores 2 --configfile config/zoo-hub.yaml
#
# FILL IN ON FIRST USE:
# - revision: the commits below are the ones that added each repo's model files, read from stored
#   copies of the repos' hub pages, not checked against the live hub. A wrong one fails the fetch
#   with "hub ... has no revision ...": replace it with the commit shown on the repo's
#   "Files and versions" page.
# - sha256: not known here. The first fetch records each file's hash (printed in
#   logs/imports_fetch/<name>.log and kept in results/external-sources/<name>.json) and enforces it
#   from then on; copy them here as `sha256: {model: ..., config: ..., normalization: ...}` to pin
#   them in the config itself.
# - expected_return: rl-baselines3-zoo's benchmark.md (ppo 2865.9, sac 3073.1 on the old gym env);
#   no published number for trpo is known here: take it from the repo's results.json.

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
  tolerance: 400
  sha256_policy: require     # hub entries must pin a commit revision
  subpolicies:
    - name: ppo-zoo
      algo: ppo
      env: AntBulletEnv-v0
      hub: sb3/ppo-AntBulletEnv-v0
      revision: 62ed6b974057a0439e9a3157ee9c1fc14d52eeff   # FILL IN: confirm on first use (see above)
      expected_return: 2865.9
    - name: trpo-zoo
      algo: trpo
      env: AntBulletEnv-v0
      hub: sb3/trpo-AntBulletEnv-v0
      revision: 404413eefdf25672c867f3650cd378afac8b9117   # FILL IN: confirm on first use (see above)
    - name: sac-zoo
      algo: sac
      env: AntBulletEnv-v0
      hub: sb3/sac-AntBulletEnv-v0
      revision: 6d98fc715750ceae907a13479423c7725ed9302c   # FILL IN: confirm on first use (see above)
      expected_return: 3073.1

scenarios:
  zoo: {rule: fixed, members: [ppo-zoo, trpo-zoo, sac-zoo]}

picker:
  terms: [1, 3, 6, 9, 12, 15]
  seeds: [0, 1, 2, 3, 4]
  variants:
    paper: {update: paper, observe: current}

stats:
  confidence: 0.95
  bootstrap_reps: 10000
  seed: 12345
  moving_average: 5
  reference: best_member

report:
  title: "The Picker over rl-baselines3-zoo's AntBulletEnv-v0 agents"
