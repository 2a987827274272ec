# AntSwitchingLameRandom-v0: AntSwitchingLame-v0 with the condition at each reset drawn at random (SwitchingJoints
# start: random, from the wrapper's own generator seeded by the reset seed), then alternating every 100 steps as
# there. In AntSwitchingLame-v0 every episode starts front lame, so the front-lame skill alone always begins in its
# own body and the hind-lame skill never does; here each member alone meets each condition first about equally
# often: the fair member baseline of the switching task (issue 22). Same spaces, same members.
id: AntBulletEnv-v0                    # the healthy ant, deformed by the wrapper below; results go under results/AntSwitchingLameRandom-v0/
module: pybullet_envs_gymnasium
max_episode_steps: 1000
# every: 100 steps. A full 1000-step episode has 5 front and 5 hind segments (a member alone is in the
# wrong body for exactly half of it, so neither member is favoured) and 9 switches, ~180 of them in a
# 20k-step quick picker run. 100 steps (1.65 s simulated) is several gait cycles, time for a skill to
# recover its gait after a switch; a picking term k loses at most k - 1 of them per switch (k <= 15).
wrappers:
  - class: picker.wrappers.SwitchingJoints
    kwargs:
      every: 100
      start: random                    # the condition at reset, drawn per episode
      conditions:
        - {joints: [hip_1, ankle_1, hip_4, ankle_4], indicator: [1, 0]}   # front lame
        - {joints: [hip_2, ankle_2, hip_3, ankle_3], indicator: [0, 1]}   # hind lame
reference_scores: null                 # the healthy ant's range does not apply to a lame one

presets:
  # paper: SB3 / sb3-contrib defaults, no observation normalisation, one env (as the paper's code).
  paper:
    ppo: {}
    trpo: {}
    sac: {}
  # zoo: rl-baselines3-zoo's tuned values for this env (hyperparams/{ppo,trpo,sac}.yml).
  # Caution: normalize: true (VecNormalize) divides the indicator, constant on a lame ant, by a variance near 0;
  # a member trained so sees another env's indicator as a +-10 outlier. `paper` does not normalise.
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

# Budgets by name; a config picks one with `budget:`. Steps are environment steps.
budgets:
  smoke:
    subpolicy:
      ppo: {timesteps: 2048, checkpoint_every: 1024}
      trpo: {timesteps: 2048, checkpoint_every: 1024}
      sac: {timesteps: 400, checkpoint_every: 200}
    picker: {timesteps: 2000, eval_every: 1000}
  # quick: the lame skills of config/beyond.yaml. Measured (PPO, paper preset, AntFrontLame-v0, seed 0, one
  # contended core, ~490 fps): 5 deterministic episodes return 639 at 50k steps, 820 at 100k, 810 at 150k, 872
  # at 200k, all 1000 steps long: the lame ant learns to stay up on two legs, not to walk (as the healthy ant at
  # its 80k quick budget). Its 100k and 200k checkpoints returned 790-900 on their own body, 450-600 on the
  # hind-lame one (3 episodes each): a member alone is worse, not lost, in the wrong body. 150k: ~4-5 min.
  quick:
    subpolicy:
      ppo: {timesteps: 150000, checkpoint_every: 25000}
      trpo: {timesteps: 150000, checkpoint_every: 25000}
      sac: {timesteps: 12000, checkpoint_every: 4000}
    picker: {timesteps: 20000, eval_every: 10000}
  paper:
    subpolicy:
      ppo: {timesteps: 1000000, checkpoint_every: 20000}
      trpo: {timesteps: 1000000, checkpoint_every: 20000}
      sac: {timesteps: 1000000, checkpoint_every: 20000}
    picker: {timesteps: 500000, eval_every: 10000}
