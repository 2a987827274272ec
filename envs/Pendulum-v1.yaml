# Pendulum-v1: gymnasium's classic control task (3-dim observations, 1-dim action, 200-step episodes).
# Fast enough for tests and the smoke configuration; not part of the paper.
id: Pendulum-v1
module: gymnasium.envs.classic_control
max_episode_steps: 200
wrappers: []
reference_scores: null

presets:
  paper:
    ppo: {}
    trpo: {}
    sac: {}
  zoo:   # rl-baselines3-zoo's tuned values for Pendulum-v1
    ppo:
      n_envs: 4
      hyperparams: {n_steps: 1024, gae_lambda: 0.95, gamma: 0.9, n_epochs: 10, ent_coef: 0.0, learning_rate: 1.0e-3,
                    clip_range: 0.2, use_sde: true, sde_sample_freq: 4}
    trpo:
      n_envs: 2
      hyperparams: {n_steps: 1024, gamma: 0.9, n_critic_updates: 15, use_sde: true, sde_sample_freq: 4}
    sac:
      hyperparams: {learning_rate: 1.0e-3}

budgets:
  smoke:
    subpolicy:
      ppo: {timesteps: 1024, checkpoint_every: 512}
      trpo: {timesteps: 1024, checkpoint_every: 512}
      sac: {timesteps: 600, checkpoint_every: 300}
    picker: {timesteps: 1200, eval_every: 400}
  quick:
    subpolicy:
      ppo: {timesteps: 40000, checkpoint_every: 4000}
      trpo: {timesteps: 40000, checkpoint_every: 4000}
      sac: {timesteps: 8000, checkpoint_every: 1000}
    picker: {timesteps: 20000, eval_every: 2000}
  paper:
    subpolicy:
      ppo: {timesteps: 200000, checkpoint_every: 10000}
      trpo: {timesteps: 200000, checkpoint_every: 10000}
      sac: {timesteps: 40000, checkpoint_every: 2000}
    picker: {timesteps: 100000, eval_every: 2000}
