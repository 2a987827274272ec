"""Picker stage: ``PickerEnv`` (env.py), the DQN learner (learner.py, its fused TD update in fused.py) and one picker run (train.py)."""
