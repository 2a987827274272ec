# Re-analysis of the paper's own published results (data/paper-results/): no training, no evaluation;
# the statistics and report stages only. One run per configuration, so the claims audit's headline rests
# on the within-run level (the 5 episodes of each last evaluation point).
#   snakemake --cores 2 --configfile config/paper-results.yaml

envs: [AntBulletEnv-v0]
budget: paper
seeds: [0]
subpolicies: {algos: [], archs: []}
evaluation: {episodes: 5, final_episodes: 5}
picker:
  terms: [1, 3, 6, 9, 12, 15]
  variants:
    original: {update: paper, observe: reset}   # the paper's code: the Q-network sees the episode's first observation

stats:
  bootstrap_reps: 2000
  seed: 12345

report:
  title: "Re-analysis of the Picker paper's published results"

external_results:
  only: true
  scenarios:
    - {env: AntBulletEnv-v0, name: similar, rule: similar, members: {ppo: 996, trpo: 963, sac: 983}}
    - {env: AntBulletEnv-v0, name: differ, rule: differ, members: {ppo: 2024, trpo: 1000, sac: 557}}
  runs:
    - {format: picker_curve, path: data/paper-results/differ_k1.csv, env: AntBulletEnv-v0, kind: picker, scenario: differ, variant: original, term: 1, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/differ_k6.csv, env: AntBulletEnv-v0, kind: picker, scenario: differ, variant: original, term: 6, source: picker-paper}
    - {format: picker_selections, path: data/paper-results/differ_k1_selection.csv, env: AntBulletEnv-v0, kind: picker, scenario: differ, variant: original, term: 1, source: picker-paper}
    - {format: picker_selections, path: data/paper-results/differ_k6_selection.csv, env: AntBulletEnv-v0, kind: picker, scenario: differ, variant: original, term: 6, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k1.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 1, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k3.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 3, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k6.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 6, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k9.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 9, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k12.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 12, source: picker-paper}
    - {format: picker_curve, path: data/paper-results/similar_k15.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 15, source: picker-paper}
    - {format: picker_selections, path: data/paper-results/similar_k1_selection.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 1, source: picker-paper}
    - {format: picker_selections, path: data/paper-results/similar_k3_selection.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 3, source: picker-paper}
    - {format: picker_selections, path: data/paper-results/similar_k6_selection.csv, env: AntBulletEnv-v0, kind: picker, scenario: similar, variant: original, term: 6, source: picker-paper}
