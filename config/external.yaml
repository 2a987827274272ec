# Pickers over imported sub-policies only: no sub-policy is trained (issue 6).
# The checkpoints are fixtures made by a command (docs/reusing-policies.md):
#   python -m tools.fixtures fixtures/external
#   snakemake --cores 2 --configfile config/external.yaml
# They cover the four loading cases: an SB3 2.x zip, an SB3 1.x zip pickled under old gym,
# a 1.x zip with the paper's shared net_arch (converted onto LeakyTrunk), an rl-zoo run folder
# (vecnormalize.pkl + TimeFeatureWrapper). Their numbers mean nothing (tiny models on Pendulum).

envs: [Pendulum-v1]
budget: smoke
seeds: [0]
threads: 1

subpolicies:
  algos: []                  # train nothing
  archs: []

evaluation:
  episodes: 10               # re-evaluation of every imported policy (and picker curve points)
  final_episodes: 5
  seed: 1000000
  final_seed: 2000000

external:
  tolerance: 400             # default absolute tolerance of expected_return (return units)
  subpolicies:
    - name: ppo-2x
      algo: ppo
      zip: fixtures/external/sb3-2x-ppo.zip
      # sha256: <64 hex digits>   # pin a file: the import refuses a mismatch before unpickling anything
    - name: sac-1x
      algo: sac
      zip: fixtures/external/sb3-1x-sac.zip
    - name: ppo-shared
      algo: ppo
      zip: fixtures/external/sb3-1x-shared-ppo.zip
    - name: ppo-zoo
      algo: ppo
      zoo: fixtures/external/zoo/ppo/Pendulum-v1_1
      # expected_return: 2865    # e.g. the zoo's published score; the report flags a re-evaluation off by > tolerance

scenarios:
  imported: {rule: fixed, members: [ppo-2x, sac-1x, ppo-shared, ppo-zoo]}

picker:
  terms: [1, 6]
  variants:
    paper: {update: paper, observe: current}

stats:
  confidence: 0.95
  bootstrap_reps: 200
  seed: 12345
  moving_average: 5
  reference: best_member
