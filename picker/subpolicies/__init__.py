"""Sub-policy stage: train PPO / TRPO / SAC with SB3 and evaluate every checkpoint."""
