"""Picker stage: ``PickerEnv`` (env.py), the DQN's pieces (dqn.py), the learner's training loop (learner.py) over
the reference TD update or its fused form (fused.py), and one picker run (train.py, its command cli.py)."""
