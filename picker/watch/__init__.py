"""Watching a run: ``python -m picker watch RUN_DIR`` replays a traced final episode of a picker (or one of its members
alone) off-screen and writes it as an mp4, each frame marked with the acting member (picker/watch/cli.py)."""
