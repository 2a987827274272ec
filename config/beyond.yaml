# The experiments the paper's conclusion proposes (issue 12), at the quick budget:
# - two lame ants (front legs / hind legs disabled, envs/AntFrontLame-v0.yaml, AntHindLame-v0.yaml)
#   each train one PPO skill;
# - "switching": on AntSwitchingLame-v0 the lame pair alternates every 100 steps, shown by an
#   indicator in the observation: the picker must pick by observation (claims C6, C7), against each
#   member alone, the random picker, the oracle that picks by the indicator, and the observe: reset
#   variant that cannot see the switch;
# - "synergy": the two lame skills as members on the healthy ant (AntIndicated-v0: the same spaces,
#   indicator [0, 0]), the paper's proposed synergy test (claim C8).
#   snakemake --cores 2 --configfile config/beyond.yaml

envs: [AntFrontLame-v0, AntHindLame-v0, AntSwitchingLame-v0, AntIndicated-v0]
budget: quick
seeds: [0]                   # sub-policy training seeds
threads: 1

subpolicies:
  algos: [ppo]
  archs: [mlp]
  preset: paper
  envs: [AntFrontLame-v0, AntHindLame-v0]   # skills are trained on the lame ants only

evaluation:
  episodes: 10
  final_episodes: 10
  seed: 1000000
  final_seed: 2000000

scenarios:
  # members[i] is the skill of the switching wrapper's condition i (front lame, then hind lame)
  switching:
    rule: fixed
    role: switching
    envs: [AntSwitchingLame-v0]
    oracle: true
    members: ["AntFrontLame-v0:ppo-mlp/seed0", "AntHindLame-v0:ppo-mlp/seed0"]
  synergy:
    rule: fixed
    role: synergy
    envs: [AntIndicated-v0]
    members: ["AntFrontLame-v0:ppo-mlp/seed0", "AntHindLame-v0:ppo-mlp/seed0"]

picker:
  seeds: [0, 1, 2, 3, 4, 5]  # picker and baseline run seeds: the claims are about these runs (3 seeds ran in 19 min)
  terms: [1, 6]
  variants:
    paper: {update: paper, observe: current}
    original: {update: paper, observe: reset}   # cannot see the switch (the original code's defect), claim C7

stats:
  confidence: 0.95
  bootstrap_reps: 2000
  seed: 12345
  moving_average: 5
  reference: best_member

report:
  title: "Beyond the paper: lame ants, a switching task and a synergy test"
  videos: true               # the videos target in the run: switching and synergy pickers at k=1 and k=6 (seed 0), and the oracle
