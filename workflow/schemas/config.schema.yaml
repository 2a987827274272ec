$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  picker-bench configuration. Each top-level section belongs to one stage
  (workflow/rules/<stage>.smk). Environment names are checked against envs/*.yaml
  by picker.config.check, which also runs this schema.
type: object
additionalProperties: false
required: [envs, budget, seeds, subpolicies, evaluation, picker]
properties:
  envs:
    description: environments to run; each needs envs/<name>.yaml
    type: array
    items: {type: string}
    minItems: 1
    uniqueItems: true
  budget:
    description: budget name looked up in every env spec's `budgets`
    type: string
    enum: [smoke, quick, paper]
  seeds:
    description: training seeds of sub-policies and pickers; evaluation seeds start at 1,000,000
    type: array
    items: {type: integer, minimum: 0, maximum: 99999}
    minItems: 1
    uniqueItems: true
  threads:
    description: torch threads per job
    type: integer
    minimum: 1
    default: 1

  subpolicies:
    type: object
    additionalProperties: false
    properties:
      algos:
        description: algorithms to train (empty to train none, e.g. with external sub-policies only)
        type: array
        items: {type: string, enum: [ppo, trpo, sac]}
        uniqueItems: true
      archs:
        type: array
        items: {type: string, enum: [mlp, leaky]}
        uniqueItems: true
      preset:
        type: string
        enum: [paper, zoo]
        default: paper
    required: [algos, archs]

  evaluation:
    type: object
    additionalProperties: false
    properties:
      episodes: {type: integer, minimum: 1, default: 10, description: deterministic episodes per curve point}
      final_episodes: {type: integer, minimum: 1, default: 50, description: episodes of each final evaluation}
      seed: {type: integer, minimum: 1000000, default: 1000000, description: first reset seed of every curve evaluation}
      final_seed: {type: integer, minimum: 1000000, default: 2000000, description: final evaluation of run seed s starts at final_seed + 1000 * s}
    required: [episodes, final_episodes]

  # --- owned by the picker stage (workflow/rules/scenarios.smk, picker.smk, baselines.smk) ---
  scenarios:
    type: object
  picker:
    type: object
    properties:
      terms:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        uniqueItems: true
  baselines:
    type: object

  # --- owned by the stats stage (workflow/rules/stats.smk) ---
  stats:
    type: object
  external_results:
    type: [object, "null"]

  # --- owned by the report stage (workflow/rules/report.smk) ---
  report:
    type: object

  # --- owned by the external sub-policies stage (workflow/rules/external.smk) ---
  external:
    type: [object, "null"]
