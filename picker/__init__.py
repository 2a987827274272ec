"""picker-bench: a reproducible harness for the Picker (a DQN that picks among existing sub-policies)."""

__version__ = "0.1.0"
