"""The picker stage: ``PickerEnv`` (env.py), the DQN learner (learner.py), scenarios (scenario.py),
baselines (baselines.py) and the ``pick`` command (run.py)."""
