# AntBulletEnv-v0: the paper's environment (28-dim observations, 8-dim actions, 1000-step episodes).
id: AntBulletEnv-v0
module: pybullet_envs_gymnasium        # imported before gymnasium.make, to register the id
max_episode_steps: 1000
wrappers: []                           # applied to every env, e.g. [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {}}]
reference_scores: {random: 300, expert: 3500}   # rl-baselines3-zoo's normalisation range

presets:
  # paper: SB3 / sb3-contrib defaults, no observation normalisation, one env (as the paper's code).
  paper:
    ppo: {}
    trpo: {}
    sac: {}
    a2c: {}
    ddpg: {}
    td3: {}
    tqc: {}
  # zoo: rl-baselines3-zoo's tuned values for this env (hyperparams/<algo>.yml; its lin_ schedules kept constant,
  # its noise_type/noise_std built as action_noise by the trainer).
  zoo:
    ppo:
      normalize: true
      n_envs: 16
      hyperparams: {batch_size: 128, n_steps: 512, gamma: 0.99, gae_lambda: 0.9, n_epochs: 20, ent_coef: 0.0,
                    sde_sample_freq: 4, max_grad_norm: 0.5, vf_coef: 0.5, learning_rate: 3.0e-5, use_sde: true,
                    clip_range: 0.4}
      policy_kwargs: {log_std_init: -1, ortho_init: false, activation_fn: ReLU, net_arch: {pi: [256, 256], vf: [256, 256]}}
    trpo:
      normalize: true
      n_envs: 2
      hyperparams: {batch_size: 128, n_steps: 1024, gamma: 0.99, gae_lambda: 0.95, sub_sampling_factor: 1,
                    cg_max_steps: 25, cg_damping: 0.1, n_critic_updates: 20, learning_rate: 1.0e-3}
    sac:
      hyperparams: {learning_rate: 7.3e-4, buffer_size: 300000, batch_size: 256, ent_coef: auto, gamma: 0.98,
                    tau: 0.02, train_freq: 8, gradient_steps: 8, learning_starts: 10000, use_sde: true}
      policy_kwargs: {log_std_init: -3, net_arch: [400, 300]}
    a2c:   # hyperparams/a2c.yml, pybullet-defaults (learning_rate lin_0.00096 kept constant)
      normalize: true
      n_envs: 4
      hyperparams: {n_steps: 8, gamma: 0.99, gae_lambda: 0.9, ent_coef: 0.0, vf_coef: 0.4, max_grad_norm: 0.5,
                    use_rms_prop: true, normalize_advantage: false, learning_rate: 9.6e-4, use_sde: true}
      policy_kwargs: {log_std_init: -2, ortho_init: false}
    ddpg:   # hyperparams/ddpg.yml (values of the published sb3/ddpg-AntBulletEnv-v0 agent)
      wrappers: [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {max_steps: 1000}}]
      hyperparams: {gamma: 0.98, buffer_size: 200000, learning_starts: 10000, noise_type: normal, noise_std: 0.1,
                    train_freq: [1, episode], gradient_steps: -1, learning_rate: 7.0e-4}
      policy_kwargs: {net_arch: [400, 300]}
    td3:   # hyperparams/td3.yml
      wrappers: [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {max_steps: 1000}}]
      hyperparams: {gamma: 0.98, buffer_size: 200000, learning_starts: 10000, noise_type: normal, noise_std: 0.1,
                    train_freq: [1, episode], gradient_steps: -1, learning_rate: 1.0e-3}
      policy_kwargs: {net_arch: [400, 300]}
    tqc:   # hyperparams/tqc.yml
      wrappers: [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {max_steps: 1000}}]
      hyperparams: {learning_rate: 7.3e-4, buffer_size: 300000, batch_size: 256, ent_coef: auto, gamma: 0.98,
                    tau: 0.02, train_freq: 64, gradient_steps: 64, learning_starts: 10000, use_sde: true}
      policy_kwargs: {log_std_init: -3, net_arch: [400, 300]}

# Budgets by name; a config picks one with `budget:`. Steps are environment steps.
budgets:
  smoke:
    subpolicy:
      ppo: {timesteps: 2048, checkpoint_every: 1024}
      trpo: {timesteps: 2048, checkpoint_every: 1024}
      sac: {timesteps: 400, checkpoint_every: 200}
      a2c: {timesteps: 2048, checkpoint_every: 1024}
      ddpg: {timesteps: 400, checkpoint_every: 200}
      td3: {timesteps: 400, checkpoint_every: 200}
      tqc: {timesteps: 400, checkpoint_every: 200}
    picker: {timesteps: 2000, eval_every: 1000}
  quick:   # config/config.yaml's budget, sized (issue 20 item 7) for its whole sequential DAG in 45 min on 2 idle cores
    subpolicy:
      ppo: {timesteps: 80000, checkpoint_every: 20000}
      trpo: {timesteps: 80000, checkpoint_every: 20000}
      # 8k, was 12k: measured 2026-12-18 (2 seeds x 2 networks), SAC's mean return was 373 at 8k and 368 at 12k,
      # and its last 4k steps (and their checkpoint) were ~13% of the sub-policy stage's CPU
      sac: {timesteps: 8000, checkpoint_every: 2000}
      a2c: {timesteps: 80000, checkpoint_every: 20000}   # each family takes its leader's steps (PPO's, SAC's)
      ddpg: {timesteps: 8000, checkpoint_every: 2000}
      td3: {timesteps: 8000, checkpoint_every: 2000}
      tqc: {timesteps: 8000, checkpoint_every: 2000}
    # 10 curve points (Fig. 3) of 5 greedy episodes each, as the paper's curve evaluations had. 10k steps, was 20k:
    # measured 2026-12-18 (default run, 2 curve seeds), every term's mean curve was flat from the first point
    # (2k steps) to the last, e.g. differ k=1 855 -> 868, similar k=6 666 -> 631; training was ~60% of a picker
    # job without curves. Only picker.curve_seeds seeds get curves
    picker: {timesteps: 10000, eval_every: 1000, eval_episodes: 5}
  paper:
    subpolicy:
      ppo: {timesteps: 1000000, checkpoint_every: 20000}
      trpo: {timesteps: 1000000, checkpoint_every: 20000}
      sac: {timesteps: 1000000, checkpoint_every: 20000}
      a2c: {timesteps: 1000000, checkpoint_every: 20000}
      ddpg: {timesteps: 1000000, checkpoint_every: 20000}
      td3: {timesteps: 1000000, checkpoint_every: 20000}
      tqc: {timesteps: 1000000, checkpoint_every: 20000}
    # ~500k env steps, as the paper's selection counts. Curve: the paper's have 50 points (a greedy
    # evaluation after every 2nd of its 100 training episodes), so 500k / 50 = 10,000 steps apart.
    # At 10 episodes of <= 1000 steps a point, curve evaluation costs <= 1x the training steps
    # (it was 5x at 2,000, which plotted 250 points the paper never had).
    picker: {timesteps: 500000, eval_every: 10000}
