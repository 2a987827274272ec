"""``python -m picker watch RUN_DIR``: replay a traced final-evaluation episode and write it as a video.

RUN_DIR is a picker run folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) with its
``trace.npz``. The episode is replayed from the recorded reset seed, the earlier episodes of the final evaluation
first (unrendered, so that the env's random state is the one the episode had), with the recorded decisions
(``--actor picker``) or with one member alone (``--actor member:NAME``). Frames come from the env's own off-screen
renderer (pybullet's TinyRenderer for the bullet envs: no display needed); each has a banner in the acting member's
colour (the report's member colours) naming the member, the env step, the term and, where the env reports one,
the condition. The picker's replay must equal the record step for step (members and rewards), or nothing is
written. The video is an H.264 mp4 (imageio with imageio-ffmpeg's bundled ffmpeg).

    python -m picker watch results/AntBulletEnv-v0/pickers/differ/paper/k6/seed0 --episode 0 --out differ-k6.mp4
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from picker import cli
from picker.io import atomic_path, read_json

PROG = "python -m picker watch"
BANNER = 22  # pixels


class WatchError(ValueError):
    """Bad input to watch: names the value, where it came from and what is accepted."""


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker watch``."""

    run: str = field(metadata={"positional": True})
    """picker run folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) with trace.npz"""
    episode: int = 0
    """traced final episode to replay (0 .. evaluation.trace_episodes - 1)"""
    actor: str = "picker"
    """who acts: picker (the recorded decisions) or member:NAME (that member alone, on the same episode)"""
    out: str = ""
    """output video (default RUN/watch-episode{EPISODE}-{actor}.mp4)"""
    steps: int | None = None
    """render only the first STEPS env steps of the episode (default: all)"""
    fps: int = 30
    """frames per second of the video"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, __doc__)


class FrameCapture(gym.Wrapper):
    """Renders a frame after every env step while ``capturing`` (and keeps it in ``frames``)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.capturing = False
        self.frames: list[np.ndarray] = []

    def step(self, action: Any) -> Any:
        out = self.env.step(action)
        if self.capturing:
            self.frames.append(np.asarray(self.env.render(), dtype=np.uint8))
        return out


@dataclass
class Loaded:
    """A picker run as the watch and retrace tools need it."""

    folder: Path
    summary: dict[str, Any]
    final: dict[str, Any]
    spec: Any
    members: list[Any]
    scenario_path: Path

    @property
    def term(self) -> int:
        return int(self.summary["term"])


def load_run(folder: str | Path) -> Loaded:
    """The run's summary, final record, env spec and members (its recorded scenario, next to its pickers/ folder)."""
    from picker.pickers import train as run

    folder = Path(folder)
    for name in ("final.json", "summary.json"):
        if not (folder / name).is_file():
            raise WatchError(f"{folder}: no {name}; expected a picker run folder "
                             "(results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed})")
    summary, final = read_json(folder / "summary.json"), read_json(folder / "final.json")
    parts = folder.resolve().parts
    if "pickers" not in parts:
        raise WatchError(f"{folder}: not under a pickers/ folder; expected results/{{env}}/pickers/...")
    root = Path(*parts[:len(parts) - 1 - parts[::-1].index("pickers")])
    scenario_path = root / "scenarios" / f"{summary['scenario']}.json"
    spec = run.load_spec(str(summary["env"]))
    _, members = run.load_members(scenario_path, spec)
    return Loaded(folder, summary, final, spec, members, scenario_path)


def read_trace(folder: Path) -> dict[str, np.ndarray]:
    from picker.stats.ingest import IngestError
    from picker.stats.ingest import read_trace as read_checked

    path = folder / "trace.npz"
    try:
        trace = read_checked(path)  # the stats stage's reader: a damaged or inconsistent file is named
    except IngestError as exc:
        raise WatchError(str(exc)) from exc
    if trace is None:
        raise WatchError(f"{path} does not exist: the run traced no final episode (evaluation.trace_episodes 0, or a "
                         "run made before traces: python tools/retrace.py RUN_DIR writes one)")
    return trace


def member_colour(names: list[str], name: str) -> tuple[int, int, int]:
    """The report's colour of a member (picker.report.figures.member_colours: the colorblind palette in sorted name
    order), as 0-255 RGB."""
    import seaborn as sns

    palette = sns.color_palette("colorblind")
    r, g, b = palette[sorted(set(names)).index(name) % len(palette)]
    return int(255 * r), int(255 * g), int(255 * b)


def overlay(frame: np.ndarray, text: str, colour: tuple[int, int, int]) -> np.ndarray:
    """``frame`` with a banner on top in ``colour`` holding ``text`` (white or black, whichever reads)."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame[..., :3])
    canvas = Image.new("RGB", (image.width, image.height + BANNER), colour)
    canvas.paste(image, (0, BANNER))
    ink = (0, 0, 0) if sum(colour) > 450 else (255, 255, 255)
    ImageDraw.Draw(canvas).text((6, 5), text, fill=ink)
    return np.asarray(canvas)


@dataclass
class Replay:
    frames: list[np.ndarray]
    members: list[int]
    rewards: list[float]
    conditions: list[int]


def replay(loaded: Loaded, trace: dict[str, np.ndarray], episode: int, actor: int | None,
           steps: int | None) -> Replay:
    """Episodes 0..``episode`` of the final evaluation from its reset seed; frames of ``episode`` only.
    ``actor`` None: the recorded decisions; else that member index at every decision."""
    from picker.pickers.env import PickerEnv
    from picker.pickers.learner import replay_env_warm_up

    capture = FrameCapture(loaded.spec.make(render_mode="rgb_array"))
    env = PickerEnv(capture, loaded.members, loaded.term if actor is None else 1)
    out = Replay([], [], [], [])
    recorded = trace["step_member"][trace["step_decision"]].tolist()
    per_episode = [int((trace["decision_episode"] == e).sum()) for e in range(episode + 1)]
    cursor = 0
    replay_env_warm_up(env, int(trace["env_reset_before"]) if "env_reset_before" in trace else 0,
                       int(loaded.final["eval_seed"]))
    try:
        for e in range(episode + 1):
            env.reset(seed=int(loaded.final["eval_seed"]) if e == 0 else None)
            capture.capturing = e == episode
            done, decision = False, 0
            while not done:
                if actor is None:
                    if decision >= per_episode[e]:
                        raise WatchError(f"episode {e} replayed past its {per_episode[e]} recorded decisions")
                    action = recorded[cursor]
                    cursor += 1
                else:
                    action = actor
                decision += 1
                env.step_log = [] if e == episode else None
                _, _, terminated, truncated, info = env.step(action)
                if e == episode:
                    out.members += [action] * info["steps"]
                    out.rewards += [r for r, _ in env.step_log]
                    out.conditions += [c for _, c in env.step_log]
                done = terminated or truncated or (e == episode and steps is not None and len(out.members) >= steps)
    finally:
        env.close()
    out.frames = capture.frames
    if steps is not None:
        out.frames, out.members, out.rewards, out.conditions = (
            x[:steps] for x in (out.frames, out.members, out.rewards, out.conditions))
    return out


def banner_texts(result: Replay, names: list[str], term: int, actor: int | None) -> list[str]:
    """Each frame's banner: the acting member, the env step, the term (1 for a member alone), the condition."""
    return [f"{names[m]}  step {t}  k={term if actor is None else 1}" + (f"  condition {c}" if c >= 0 else "")
            + ("" if actor is None else "  (alone)")
            for t, (m, c) in enumerate(zip(result.members, result.conditions))]


def check_against_trace(result: Replay, trace: dict[str, np.ndarray], episode: int) -> None:
    """The picker's replay must equal the record: the same member and the same reward at every step."""
    at = trace["step_episode"] == episode
    n = len(result.members)
    members, rewards = trace["step_member"][at][:n], trace["step_reward"][at][:n]
    for t, (a, b, r, s) in enumerate(zip(result.members, members, result.rewards, rewards)):
        if a != b or r != s:
            raise WatchError(f"the replay departs from trace.npz at env step {t} of episode {episode}: member {a}, "
                             f"reward {r!r} replayed; member {b}, reward {s!r} recorded (other software or CPU?)")


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        loaded = load_run(args.run)
        trace = read_trace(loaded.folder)
        names = [str(n) for n in trace["members"]]
        traced = sorted(set(trace["step_episode"].tolist()))
        if args.episode not in traced:
            raise WatchError(f"--episode {args.episode}: the trace holds episodes {traced} (evaluation.trace_episodes)")
        if args.actor == "picker":
            actor = None
        elif args.actor.startswith("member:") and args.actor.split(":", 1)[1] in names:
            actor = names.index(args.actor.split(":", 1)[1])
        else:
            raise WatchError(f"--actor {args.actor!r}: accepted: picker, " + ", ".join(f"member:{n}" for n in names))
        if args.steps is not None and args.steps < 1 or args.fps < 1:
            raise WatchError(f"--steps {args.steps} and --fps {args.fps} must be >= 1")
    except WatchError as exc:
        print(f"watch: {exc}", file=sys.stderr)
        return 2
    started = time.perf_counter()
    try:
        result = replay(loaded, trace, args.episode, actor, args.steps)
        if actor is None:
            check_against_trace(result, trace, args.episode)
    except WatchError as exc:
        print(f"watch: {exc}", file=sys.stderr)
        return 1
    label = "picker" if actor is None else names[actor]
    texts = banner_texts(result, names, loaded.term, actor)
    frames = [overlay(frame, text, member_colour(names, names[m]))
              for frame, text, m in zip(result.frames, texts, result.members)]
    out = Path(args.out or loaded.folder / f"watch-episode{args.episode}-{label}.mp4")
    import imageio.v2 as imageio

    with atomic_path(out, suffix=".mp4") as tmp:
        with imageio.get_writer(tmp, fps=args.fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error",
                                output_params=["-pix_fmt", "yuv420p"]) as writer:
            for frame in frames:
                writer.append_data(frame)
    seconds = time.perf_counter() - started
    print(f"watch: wrote {out}: {len(frames)} frames of episode {args.episode} ({label}), return "
          f"{sum(result.rewards):.1f}, {seconds:.1f} s")
    return 0
