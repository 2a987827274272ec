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
    description: training seeds of the sub-policies (and of the pickers unless picker.seeds is given); evaluation seeds start at 1,000,000
    type: array
    items: {type: integer, minimum: 0, maximum: 99999}
    minItems: 1
    uniqueItems: true
  budgets:
    description: "step counts that replace the env specs' budgets.<budget> for this run, in every env (e.g. {picker: {timesteps: 60000}}); recorded in results/config.json and named in the report's banner"
    type: object
    additionalProperties: false
    properties:
      picker:
        type: object
        additionalProperties: false
        properties:
          timesteps: {type: integer, minimum: 1, description: picker training env steps}
          eval_every: {type: integer, minimum: 1, description: env steps between greedy curve evaluations}
          eval_episodes: {type: integer, minimum: 1, description: "greedy episodes per picker curve point (default: evaluation.episodes)"}
      subpolicy:
        type: object
        additionalProperties: false
        propertyNames: {enum: [ppo, trpo, sac, a2c, ddpg, td3, tqc]}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            timesteps: {type: integer, minimum: 1, description: sub-policy training env steps}
            checkpoint_every: {type: integer, minimum: 1, description: env steps between saved and evaluated checkpoints}
  threads:
    description: torch threads per job
    type: integer
    minimum: 1
    default: 1
  reproducibility:
    description: >
      portable: every job runs with the CPU-dispatch and thread settings of picker/reproducibility.py
      (torch, MKL, numpy, OpenBLAS and oneDNN on their generic x86-64 paths, one thread), so results are
      bitwise equal on any x86-64 CPU with the same versions; avx2: torch's and numpy's AVX2 kernels, OpenBLAS
      at its Haswell core type and torch's matrix products through numpy's OpenBLAS instead of MKL
      (picker/blas.py), bitwise equal on any x86-64 CPU with AVX2 and FMA, Intel or AMD; machine: the
      libraries choose kernels by CPU, results repeat on this CPU only. Recorded with the effective settings in results/config.json.
      Default avx2. What each class pins and costs: docs/reproducibility.md.
    type: string
    enum: [portable, avx2, machine]
    default: avx2

  subpolicies:
    type: object
    additionalProperties: false
    properties:
      algos:
        description: algorithms to train (empty to train none, e.g. with external sub-policies only)
        type: array
        items: {type: string, enum: [ppo, trpo, sac, a2c, ddpg, td3, tqc]}
        uniqueItems: true
      archs:
        type: array
        items: {type: string, enum: [mlp, leaky]}
        uniqueItems: true
      preset:
        type: string
        enum: [paper, zoo]
        default: paper
      envs:
        description: "envs the sub-policies are trained on (default: every env); a scenario on another env takes them as '{env}:{algo}-{arch}/seed{seed}' members"
        type: array
        items: {type: string}
        minItems: 1
        uniqueItems: true
    required: [algos, archs]

  evaluation:
    type: object
    additionalProperties: false
    properties:
      episodes: {type: integer, minimum: 1, default: 10, description: deterministic episodes per curve point}
      final_episodes: {type: integer, minimum: 1, default: 50, description: episodes of each final evaluation}
      seed: {type: integer, minimum: 1000000, default: 1000000, description: first reset seed of every curve evaluation}
      final_seed: {type: integer, minimum: 1000000, default: 2000000, description: final evaluation of run seed s starts at final_seed + 1000 * s}
      trace_episodes: {type: integer, minimum: 0, default: 2, description: "the first episodes of every picker's final evaluation recorded step by step (trace.npz: acting member, reward, condition, Q-values)"}
    required: [episodes, final_episodes]

  # --- owned by the picker stage (workflow/rules/scenarios.smk, pickers.smk, baselines.smk) ---
  scenarios:
    description: "scenario name -> how its members are chosen (picker/scenarios/build.py); results/{env}/scenarios/{name}.json"
    type: object
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    properties:
      per_seed:
        description: >
          not a scenario: true makes each sub-policy training seed (config seeds) build its own member set of every
          similar and differ scenario, from its own checkpoints by the same rule, named <scenario>-s<seed>
          (similar-s0, similar-s1, ...), each with its own pickers and baselines at every term and picker seed
          (picker/scenarios/checks.py). Absent or false: one scenario of each name, chosen from every seed's
          checkpoints. Not with fixed scenarios, whose members name their own seeds. No default is written, so a
          config without it is recorded as it was
        type: boolean
    additionalProperties:
      type: object
      additionalProperties: false
      required: [rule]
      properties:
        rule:
          description: "similar: one checkpoint per algo near the lowest best return; differ: best of the leading algo, the others near fractions of it; fixed: the listed members (external and/or trained runs)"
          type: string
          enum: [similar, differ, fixed]
        fractions:
          description: "differ: one fraction of the lead's return per other algo, in descending order of their best (paper: 1000/2024, 557/2024); each a share of the lead's return, in (0, 1)"
          type: array
          items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          minItems: 1
        algos:
          description: >
            similar, differ: the trained algos this scenario draws its members from, one member each in this order,
            every arch and seed of each as without it; at least 2, each once, all in subpolicies.algos
            (picker/scenarios/checks.py); a differ scenario's fractions then have len(algos) - 1 entries. Absent:
            every one of subpolicies.algos. No default is written, so a config without it is recorded as it was.
            For a budget at which one algo cannot reach the floor (docs/configuration.md)
          type: array
          items: {type: string}
        members:
          description: "fixed: members, each an external sub-policy name (results/{env}/external/{name}/summary.json) or a trained run '{algo}-{arch}/seed{seed}' with optional '@best' (default), '@final' or '@<step>'; member name: the string with '/' -> '-'"
          type: array
          items: {type: string}
          minItems: 1
          uniqueItems: true
        role:
          description: "which experiment this scenario stands for in the claims audit: differ (skewed members, C2-C3) or similar (evenly matched, C4), the paper's; switching (members for conditions that alternate within an episode, C6-C7) or synergy (skills that are each incomplete, C8), its proposed next experiments; default: its rule. Give it to a fixed scenario built as one of these"
          type: string
          enum: [similar, differ, switching, synergy]
        envs:
          description: "envs this scenario's pickers and baselines run on (default: every env)"
          type: array
          items: {type: string}
          minItems: 1
          uniqueItems: true
        oracle:
          description: "fixed scenarios on an env whose wrapper alternates conditions with an indicator in the observation (picker/wrappers.py): also evaluate the oracle that plays members[i] while the indicator shows condition i (the upper bound of picking by observation)"
          type: boolean
          default: false
        member_observation:
          description: >
            what a member trained on another env observes here: env (the observation of this env, indicator
            entries included, as the picker sees it) or own (the observation its training env gave it: this env's
            indicator entries replaced by its training env's constant indicator, or dropped if it had none);
            recorded in the scenario's JSON. own is the fair switching task: a lame skill never sees the other
            condition's indicator, which it was never trained on
          type: string
          enum: [env, own]
          default: env
      allOf:
        - if: {properties: {rule: {const: differ}}}
          then: {required: [fractions]}
        - if: {properties: {rule: {const: fixed}}}
          then: {required: [members]}
  picker:
    type: object
    additionalProperties: false
    required: [terms]
    properties:
      seeds:
        description: "run seeds of the pickers and of their baselines (runs, for every statistic across runs); default: the top-level seeds. Picker claims are about picker runs, so they may need more seeds than the sub-policies"
        type: array
        items: {type: integer, minimum: 0, maximum: 99999}
        minItems: 1
        uniqueItems: true
      curve_seeds:
        description: "greedy curve evaluations during training (Figures 3 and 5, curves.csv, figure6.csv) only for the first this many picker seeds; later seeds get the final evaluation alone, which is all the claims use. null: every seed"
        type: [integer, "null"]
        minimum: 1
        default: null
      td_update:
        description: "how each TD update is computed, with the same maths: reference (autograd + torch.optim), fused (the same kernels by hand, ~3x faster; picker/pickers/fused.py), auto (fused if its start-up comparison with the reference passes on the installed torch)"
        type: string
        enum: [auto, fused, reference]
        default: auto
      terms:
        description: picking terms k (environment steps each decision holds its sub-policy); paper 1, 3, 6, 9, 12, 15
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        uniqueItems: true
      variants:
        description: "variant name -> learner variant; results/{env}/pickers/{scenario}/{variant}/..."
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            update:
              description: "paper: undiscounted sum of the k rewards, gamma per decision; smdp: discounted sum, gamma^k"
              type: string
              enum: [paper, smdp]
              default: paper
            observe:
              description: "current: the Q-network sees the current observation; reset: the episode's first (the original code's defect)"
              type: string
              enum: [current, reset]
              default: current
  baselines:
    description: no settings; baselines replay the final-evaluation episodes of `evaluation`
    type: object
    additionalProperties: false

  # --- owned by the stats stage (workflow/rules/stats.smk) ---
  stats:
    description: statistics settings (picker/stats/__init__.py documents every table)
    type: object
    additionalProperties: false
    properties:
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95, description: coverage of every interval}
      bootstrap_reps: {type: integer, minimum: 10, default: 2000, description: bootstrap resamples of every bootstrap interval}
      seed: {type: integer, minimum: 0, default: 12345, description: seed of every bootstrap (rliable's global np.random is seeded and restored)}
      moving_average: {type: integer, minimum: 1, default: 5, description: trailing moving-average window over curve points}
      reference:
        description: "normalisation reference: best_member (best member baseline's final mean) or env_spec (reference_scores.expert)"
        type: string
        enum: [best_member, env_spec]
        default: best_member
      profile_points: {type: integer, minimum: 2, default: 51, description: thresholds of each performance profile}
      efficiency_points: {type: integer, minimum: 2, default: 25, description: at most this many evenly spaced steps per sample-efficiency curve (first and last included)}
      claims:
        description: bounds of the paper's claims (claims.csv)
        type: object
        additionalProperties: false
        properties:
          within: {type: number, minimum: 0, default: 0.2, description: "C1: picker within +-within of its sub-policies"}
          even_tolerance: {type: number, minimum: 0, default: 0.2, description: "C2: term-1 largest share at most 1/M + this"}
          greedy_share: {type: number, minimum: 0, maximum: 1, default: 0.9, description: "C3: term-6 share of the best member above this"}
          synergy_terms: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2, default: [3, 9], description: "C4: closed range of terms"}
          long_term: {type: integer, minimum: 1, default: 10, description: "C5: terms above this are too long"}
          oracle_share: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.8, description: "C6: the share of the oracle's return the picker must reach on the switching task"}
          affordable_seeds: {type: integer, minimum: 2, default: 50, description: "beside an inconclusive verdict: seeds it would take, up to this many (more: 'no affordable number')"}
          affordable_episodes: {type: integer, minimum: 2, default: 1000, description: "likewise for episodes at the within-run level"}
          split_distance: {type: [number, "null"], minimum: 0, default: 0.25, description: "a similar scenario whose member is farther than this from its common return, or a differ scenario whose other member is nearer than this to the lead's (in units of |target|), is not built: no claim is decided on it (scenario_checks.csv); null: no check"}
          floor: {type: [number, "null"], minimum: 0, maximum: 1, default: 0.25, description: "a similar scenario whose member, or a differ scenario whose lead, returns less than this fraction of the way from the task's random-actions return to its best checkpoint is not built, as is any scenario of a task whose best checkpoint is not split_distance x |best| above random actions (scenario_checks.csv); null: no check"}
  audit:
    description: "how the claims audit spends seeds (picker/audit/plan.py): all of picker.seeds at once (sequential: false), or picker.seeds as the first wave, then waves of `wave` further seeds, in order, of only the configurations a still-open claim needs, until every claim is decided or a cap is reached"
    type: object
    additionalProperties: false
    properties:
      sequential: {type: boolean, default: false, description: "seeds in waves; intervals that stay valid when the audit stops on what it sees (betting confidence sequences for shares, Bonferroni over the planned looks for returns)"}
      wave: {type: integer, minimum: 1, default: 2, description: "picker seeds per wave after the first (the first wave is picker.seeds)"}
      max_seeds: {type: integer, minimum: 2, maximum: 1000, default: 12, description: "at most this many picker seeds per configuration, first wave included"}
      max_cpu_hours: {type: number, exclusiveMinimum: 0, default: 4.0, description: "no wave starts that would take the run's planned CPU (the job-cost model of picker/resources.py, the same on every machine) past this many CPU-hours"}
  external_results:
    description: results from outside the pipeline (original Picker CSVs, SB3 / zoo evaluations.npz, ...)
    type: [object, "null"]
    additionalProperties: false
    properties:
      only: {type: boolean, default: false, description: analyse these runs alone (no training, no pipeline outputs read)}
      runs:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [format, path, env, kind]
          properties:
            format: {type: string, enum: [npz, tidy_csv, picker_curve, picker_selections, final_json]}
            path: {type: string, description: file path, relative to the project root}
            env: {type: string}
            kind: {type: string, enum: [subpolicy, external, picker, member, random_picker, random_actions, oracle]}
            source: {type: string, default: external, description: "name of the source (the tables' source column)"}
            label: {type: string, description: "configuration name; default built from kind (e.g. similar/paper/k6)"}
            scenario: {type: string}
            variant: {type: string}
            term: {type: integer, minimum: 1}
            member: {type: string}
            algo: {type: string}
            arch: {type: string}
            seed: {type: integer, minimum: 0, default: 0}
            steps_per_index: {type: integer, minimum: 1, default: 1000, description: "picker_curve: env steps per index (training episode)"}
            episodes_per_point: {type: [integer, "null"], minimum: 1, default: 5, description: "picker_curve: episodes behind each mean/std"}
            step: {type: integer, minimum: 0, description: "picker_selections: training step of the counts"}
      scenarios:
        description: scenario member rewards (the Figure 6 thresholds) when no scenario json exists
        type: array
        items:
          type: object
          additionalProperties: false
          required: [env, name, members]
          properties:
            env: {type: string}
            name: {type: string}
            rule: {type: string, enum: [similar, differ]}
            members: {type: object, additionalProperties: {type: number}, description: "member -> reward"}

  # --- owned by the report stage (workflow/rules/report.smk) ---
  report:
    description: the report stage (workflow/rules/report.smk, picker/report/)
    type: object
    additionalProperties: false
    properties:
      title:
        type: string
        minLength: 1
        description: report title (default "Picker reproduction on <envs>")
      videos:
        type: boolean
        default: false
        description: >
          render the videos target (workflow/rules/videos.smk: episode 0 of the first picker seed of each scenario at
          the smallest and the middle term, and the oracle on switching scenarios) as part of the run and embed them
          in the report (HTML video with a poster frame, LaTeX still strips); off by default, as it adds minutes
      video_steps:
        type: [integer, "null"]
        minimum: 1
        default: null
        description: "render only the first video_steps env steps of each video's episode (null: the whole episode)"

  # --- owned by the external sub-policies stage (workflow/rules/imports.smk) ---
  external:
    description: >
      sub-policies trained elsewhere, imported into results/{env}/external/{name}/ (picker/imports).
      Only the files named here are opened; an expected sha256 is checked before anything is unpickled.
    type: [object, "null"]
    additionalProperties: false
    properties:
      tolerance:
        description: default absolute tolerance (return units) of entries that give expected_return
        type: number
        minimum: 0
      cache:
        description: "folder of url downloads and trust-on-first-use records (default ~/.cache/picker-bench); hub files live in the hub client's own cache (HF_HUB_CACHE)"
        type: string
      sha256_policy:
        description: "require: a url entry must give sha256, a hub entry a commit revision; trust-on-first-use: the hash (or commit) seen at the first fetch is recorded in the cache and enforced afterwards. An entry's own sha256_policy wins"
        type: string
        enum: [require, trust-on-first-use]
        default: require
      subpolicies:
        description: "each entry names exactly one source: zip, zoo, url or hub (picker/imports/sources.py checks it and names the entry)"
        type: array
        items:
          type: object
          additionalProperties: false
          required: [name, algo]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$", description: member name in scenarios and reports}
            algo: {type: string, enum: [ppo, trpo, sac, a2c, ddpg, td3, tqc], description: SB3 / sb3-contrib class that rebuilds the policy}
            env: {type: string, description: "env it was trained on (spec name or gymnasium id); must match the env it is imported for"}
            zip: {type: string, description: "an SB3 1.x or 2.x model zip"}
            normalization: {type: string, description: "with zip: observation statistics, a VecNormalize .pkl or this project's .npz"}
            wrappers:
              description: "with zip: wrappers it was trained with, as rl-zoo's env_wrapper (only TimeFeatureWrapper)"
              type: array
              items: {type: [string, object]}
            zoo: {type: string, description: "an rl-baselines3-zoo run folder (<model>, <env id>/config.yml, <env id>/vecnormalize.pkl)"}
            url: {type: string, description: "an SB3 zip to download (http, https or file URL), verified against sha256 before anything parses it (scheme checked in picker/imports/sources.py)"}
            hub: {type: string, description: "a Hugging Face Hub repo of an rl-baselines3-zoo agent (owner/name, e.g. sb3/ppo-AntBulletEnv-v0)"}
            revision: {type: string, description: "with hub: the repo commit (40 hex digits); a branch or tag only with sha256_policy trust-on-first-use"}
            sha256_policy: {type: string, enum: [require, trust-on-first-use], description: "this entry's policy (default external.sha256_policy)"}
            model: {type: string, description: "with zoo: model file inside the folder (default <env id>.zip, else best_model.zip); with hub: file in the repo (default <repo name>.zip)"}
            policy_kwargs: {type: object, description: "replace the zip's policy_kwargs (activation_fn by name, e.g. LeakyReLU)"}
            sha256:
              description: expected hex sha256 of the model, or of each file by role
              oneOf:
                - {type: string, pattern: "^[0-9a-fA-F]{64}$"}
                - type: object
                  additionalProperties: false
                  properties:
                    model: {type: string, pattern: "^[0-9a-fA-F]{64}$"}
                    normalization: {type: string, pattern: "^[0-9a-fA-F]{64}$"}
                    config: {type: string, pattern: "^[0-9a-fA-F]{64}$"}
            expected_return: {type: number, description: "the return the source reports; the report flags a re-evaluation off by more than tolerance"}
            tolerance: {type: number, minimum: 0, description: absolute tolerance for expected_return}
