# The switching and synergy tests of config/beyond.yaml made fair (issue 22, from issue 12's closing note):
# - members see only the observation they were trained on (scenarios' member_observation: own): a lame skill
#   trained with a constant indicator ([1, 0] front lame, [0, 1] hind lame) never sees the other condition's;
# - the switching ant starts each episode in a random condition (envs/AntSwitchingLameRandom-v0.yaml), so each
#   member alone meets its own body first in about half of the episodes, not always (front) or never (hind).
# Same skills (the lame ants' PPO sub-policies), terms, variants and seeds as config/beyond.yaml; the scenarios
# have their own names, so both configs can share one results tree and its sub-policies:
#   snakemake --cores 2 --configfile config/beyond-fair.yaml
envs: [AntFrontLame-v0, AntHindLame-v0, AntSwitchingLameRandom-v0, AntIndicated-v0]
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
  switching_own:
    rule: fixed
    role: switching
    envs: [AntSwitchingLameRandom-v0]
    oracle: true
    member_observation: own
    members: ["AntFrontLame-v0:ppo-mlp/seed0", "AntHindLame-v0:ppo-mlp/seed0"]
  synergy_own:
    rule: fixed
    role: synergy
    envs: [AntIndicated-v0]
    member_observation: own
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
  title: "Beyond the paper, made fair: members on their own observation, random start conditions"
  videos: true               # the videos target in the run: switching and synergy pickers at k=1 and k=6 (seed 0), and the oracle
