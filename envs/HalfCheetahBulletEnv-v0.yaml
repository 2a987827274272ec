# HalfCheetahBulletEnv-v0: pybullet half-cheetah (26-dim observations, 6-dim actions, 1000-step episodes).
id: HalfCheetahBulletEnv-v0
module: pybullet_envs_gymnasium        # imported before gymnasium.make, to register the id
max_episode_steps: 1000
wrappers: []                           # applied to every env, e.g. [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {}}]
reference_scores: null   # no published range; scores are normalised by the measured random policy and best sub-policy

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
  # zoo: rl-baselines3-zoo's tuned values (hyperparams/<algo>.yml; its lin_ schedules kept constant,
  # its noise_type/noise_std built as action_noise by the trainer).
  zoo:
    ppo:
      normalize: true
      n_envs: 16
      hyperparams: {batch_size: 128, n_steps: 512, gamma: 0.99, gae_lambda: 0.9, n_epochs: 20, ent_coef: 0.0,
                    sde_sample_freq: 4, max_grad_norm: 0.5, vf_coef: 0.5, learning_rate: 3.0e-5, use_sde: true,
                    clip_range: 0.4}
      policy_kwargs: {log_std_init: -2, ortho_init: false, activation_fn: ReLU, net_arch: {pi: [256, 256], vf: [256, 256]}}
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
    ddpg:   # hyperparams/ddpg.yml pybullet-defaults (as the published sb3/ddpg-HalfCheetahBulletEnv-v0 agent)
      wrappers: [{class: sb3_contrib.common.wrappers.TimeFeatureWrapper, kwargs: {max_steps: 1000}}]
      hyperparams: {gamma: 0.98, buffer_size: 200000, learning_starts: 10000, noise_type: normal, noise_std: 0.1,
                    train_freq: [1, episode], gradient_steps: -1, learning_rate: 1.0e-3}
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
  quick:   # config/tasks.yaml's budget (issue 39): the Ant's quick budget, so that four tasks fit ~2 h on 2 cores
    subpolicy:
      ppo: {timesteps: 80000, checkpoint_every: 20000}
      trpo: {timesteps: 80000, checkpoint_every: 20000}
      sac: {timesteps: 8000, checkpoint_every: 2000}
      a2c: {timesteps: 80000, checkpoint_every: 20000}
      ddpg: {timesteps: 8000, checkpoint_every: 2000}
      td3: {timesteps: 8000, checkpoint_every: 2000}
      tqc: {timesteps: 8000, checkpoint_every: 2000}
    picker: {timesteps: 10000, eval_every: 1000, eval_episodes: 5}   # 10 curve points of 5 episodes, as the Ant's
  paper:
    subpolicy:
      ppo: {timesteps: 1000000, checkpoint_every: 20000}
      trpo: {timesteps: 1000000, checkpoint_every: 20000}
      sac: {timesteps: 1000000, checkpoint_every: 20000}
      a2c: {timesteps: 1000000, checkpoint_every: 20000}
      ddpg: {timesteps: 1000000, checkpoint_every: 20000}
      td3: {timesteps: 1000000, checkpoint_every: 20000}
      tqc: {timesteps: 1000000, checkpoint_every: 20000}
    picker: {timesteps: 500000, eval_every: 10000}   # 50 curve points, as the paper's (envs/AntBulletEnv-v0.yaml says why)
