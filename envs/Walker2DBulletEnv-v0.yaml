# Walker2DBulletEnv-v0: pybullet's 2-D walker (22-dim observations, 6-dim actions, up to 1000-step episodes).
# Only the paper preset (SB3 / sb3-contrib defaults): rl-baselines3-zoo's tuned values for this env are not
# transcribed here, so `preset: zoo` is refused for it rather than filled in with another env's values.
id: Walker2DBulletEnv-v0
module: pybullet_envs_gymnasium        # imported before gymnasium.make, to register the id
max_episode_steps: 1000
wrappers: []
reference_scores: null   # no published range; scores are normalised by the measured random policy and best sub-policy

presets:
  paper:
    ppo: {}
    trpo: {}
    sac: {}
    a2c: {}
    ddpg: {}
    td3: {}
    tqc: {}

# Budgets by name; a config picks one with `budget:`. Steps are environment steps (as HopperBulletEnv-v0's).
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
  # config/tasks.yaml's budget (issue 39): the Ant's quick budget, so that four tasks fit ~2 h on 2 cores, but for
  # PPO's (A2C takes PPO's steps, as everywhere). At the Ant's 80k steps PPO stands near 100 on every seed measured
  # (random actions ~18), below the similar floor (~152), so similar was not built on this task. Three PPO curves
  # (seeds 0 and 1 outside the run's class, seed 0 in it) reached TRPO's level (~500) at 120k, 200k and 140k steps
  # (docs/measurements.md, 2026-12-24: Walker2D's PPO budget), so 240k: 3x the Ant's PPO steps, ~700 CPU-s more.
  quick:
    subpolicy:
      ppo: {timesteps: 240000, checkpoint_every: 20000}
      trpo: {timesteps: 80000, checkpoint_every: 20000}
      sac: {timesteps: 8000, checkpoint_every: 2000}
      a2c: {timesteps: 240000, checkpoint_every: 20000}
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
    picker: {timesteps: 500000, eval_every: 10000}
