"""``python -m picker watch RUN_DIR``: replay a traced final-evaluation episode and write it as a video.

RUN_DIR is a picker run folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) or an oracle's
(results/{env}/baselines/{scenario}/oracle/seed{seed}) with its ``trace.npz``. The episode is replayed from the
recorded reset seed, the earlier episodes of the final evaluation first (unrendered, so that the env's random state
is the one the episode had), by one actor (``--actor``):

* the run's own recorded decisions (``picker`` on a picker folder, ``oracle`` on an oracle folder; the default);
  the replay must equal the record step for step (members and rewards), or nothing is written;
* ``member:NAME``: that member alone at every step;
* ``random``: the random picker, a member drawn uniformly at each decision of the run's term (numpy Generator
  seeded with the run seed, as the random-picker baseline);
* ``oracle`` on a picker folder of a switching env: the member of the condition the observation shows, every step.

Frames come from the env's own off-screen renderer (pybullet's TinyRenderer for the bullet envs: no display
needed); each has a banner in the acting member's colour (the report's member colours) naming the member, the env
step, the term and, where the env reports one, the condition. Beside the H.264 mp4 (imageio with imageio-ffmpeg's
bundled ffmpeg) go ``<out>.poster.png`` (the middle frame) and ``<out>.stills.png`` (``--stills`` frames evenly
spaced over the episode, side by side: the report's still strip).

    python -m picker watch results/AntBulletEnv-v0/pickers/differ/paper/k6/seed0 --episode 0 --out differ-k6.mp4
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from picker import cli, layout
from picker.io import atomic_path, read_json

PROG = "python -m picker watch"
BANNER = 22  # pixels


class WatchError(ValueError):
    """Bad input to watch: names the value, where it came from and what is accepted."""


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker watch``."""

    run: str = field(metadata={"positional": True})
    """picker run folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) or oracle run folder
    (results/{env}/baselines/{scenario}/oracle/seed{seed}) with trace.npz"""
    episode: int = 0
    """traced final episode to replay (0 .. evaluation.trace_episodes - 1)"""
    actor: str = ""
    """who acts: the run's recorded decisions (picker, or oracle on an oracle folder; the default), member:NAME (that
    member alone), random (the random picker at the run's term) or oracle (the condition's member, switching envs)"""
    out: str = ""
    """output video (default RUN/watch-episode{EPISODE}-{actor}.mp4); poster and stills PNGs beside it"""
    stills: int = 6
    """frames in the stills strip (<out>.stills.png), evenly spaced over the rendered steps"""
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
    """A traced run (a picker's or an oracle's) as the watch and retrace tools need it."""

    folder: Path
    kind: str
    summary: dict[str, Any]
    final: dict[str, Any]
    spec: Any
    members: list[Any]
    scenario_path: Path

    @property
    def term(self) -> int:
        return int(self.summary["term"])

    @property
    def seed(self) -> int:
        return int(self.summary["seed"])


RUN_FOLDERS = ("a picker run folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) or an oracle's "
               "(results/{env}/baselines/{scenario}/oracle/seed{seed})")


def load_run(folder: str | Path) -> Loaded:
    """The run's summary (an oracle's: env, scenario, seed and term 1 from its final.json), final record, env spec and
    members (its recorded scenario, results/{env}/scenarios/, beside its pickers/ or baselines/ folder)."""
    from picker.pickers import train as run

    folder = Path(folder)
    if not (folder / "final.json").is_file():
        raise WatchError(f"{folder}: no final.json; expected {RUN_FOLDERS}")
    final = read_json(folder / "final.json")
    kind, fields = layout.identity(folder / "final.json", final) or (None, {})
    if kind == "picker":
        if not (folder / "summary.json").is_file():
            raise WatchError(f"{folder}: no summary.json; expected {RUN_FOLDERS}")
        summary = read_json(folder / "summary.json")
    elif kind == "oracle":
        summary = {"env": fields["env"], "scenario": fields["scenario"], "seed": fields["seed"], "term": 1}
    else:
        raise WatchError(f"{folder}: its final.json is a {kind or 'unknown'} run's; expected {RUN_FOLDERS}")
    anchor = "pickers" if kind == "picker" else "baselines"
    parts = folder.resolve().parts
    if anchor not in parts:
        raise WatchError(f"{folder}: not under a {anchor}/ folder; expected {RUN_FOLDERS}")
    root = Path(*parts[:len(parts) - 1 - parts[::-1].index(anchor)])
    scenario_path = root / "scenarios" / f"{summary['scenario']}.json"
    spec = run.load_spec(str(summary["env"]))
    _, members = run.load_members(scenario_path, spec)
    return Loaded(folder, kind, summary, final, spec, members, scenario_path)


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


@dataclass(frozen=True)
class Actor:
    """Who acts in a replay: ``choose(obs)`` picks a member at each decision, held for ``term`` env steps; None
    plays the run's recorded decisions. ``label`` names it in the file name, ``who`` in the banner ("" for the
    run's own decisions)."""

    label: str
    term: int
    choose: Callable[[np.ndarray], int] | None = None
    who: str = ""

    @property
    def recorded(self) -> bool:
        return self.choose is None


def actor_of(name: str, loaded: Loaded, names: list[str]) -> Actor:
    """The ``--actor`` NAME of a run; raises WatchError naming what is accepted."""
    from picker.baselines.evaluate import oracle_chooser, spec_indicators
    from picker.pickers.env import PickerError

    own = loaded.kind  # "picker" or "oracle": the run's own recorded decisions
    try:
        switching = bool(spec_indicators(loaded.spec))
    except PickerError:
        switching = False
    accepted = [own, "random", *(["oracle"] if own == "picker" and switching else []), *(f"member:{n}" for n in names)]
    name = name or own
    if name == own:
        return Actor(own, loaded.term)
    if name.startswith("member:") and name.split(":", 1)[1] in names:
        index = names.index(name.split(":", 1)[1])
        return Actor(names[index], 1, lambda obs: index, "alone")
    if name == "random":
        rng = np.random.default_rng(loaded.seed)
        return Actor("random", loaded.term, lambda obs: int(rng.integers(len(names))), "random")
    if name == "oracle" and own == "picker" and switching:
        try:
            return Actor("oracle", 1, oracle_chooser(loaded.spec, len(names)), "oracle")
        except PickerError as exc:
            raise WatchError(f"--actor oracle: {exc}") from exc
    raise WatchError(f"--actor {name!r}: accepted on this {own} run: " + ", ".join(accepted))


def replay(loaded: Loaded, trace: dict[str, np.ndarray], episode: int, actor: Actor, steps: int | None) -> Replay:
    """Episodes 0..``episode`` of the final evaluation from its reset seed, played by ``actor``; frames of
    ``episode`` only."""
    from picker.pickers.env import PickerEnv
    from picker.pickers.learner import replay_env_warm_up

    capture = FrameCapture(loaded.spec.make(render_mode="rgb_array"))
    env = PickerEnv(capture, loaded.members, actor.term)
    out = Replay([], [], [], [])
    recorded = trace["step_member"][trace["step_decision"]].tolist()
    per_episode = [int((trace["decision_episode"] == e).sum()) for e in range(episode + 1)]
    cursor = 0
    replay_env_warm_up(env, int(trace["env_reset_before"]) if "env_reset_before" in trace else 0,
                       int(loaded.final["eval_seed"]))
    try:
        for e in range(episode + 1):
            obs, _ = env.reset(seed=int(loaded.final["eval_seed"]) if e == 0 else None)
            capture.capturing = e == episode
            done, decision = False, 0
            while not done:
                if actor.recorded:
                    if decision >= per_episode[e]:
                        raise WatchError(f"episode {e} replayed past its {per_episode[e]} recorded decisions")
                    action = recorded[cursor]
                    cursor += 1
                else:
                    action = actor.choose(obs)
                decision += 1
                env.step_log = [] if e == episode else None
                obs, _, terminated, truncated, info = env.step(action)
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


def banner_texts(result: Replay, names: list[str], actor: Actor) -> list[str]:
    """Each frame's banner: the acting member, the env step, the term, the condition, and who chose (a member alone,
    the random picker or the oracle; nothing for the run's own decisions)."""
    who = f"  ({actor.who})" if actor.who else ""
    return [f"{names[m]}  step {t}  k={actor.term}" + (f"  condition {c}" if c >= 0 else "") + who
            for t, (m, c) in enumerate(zip(result.members, result.conditions))]


def stills_strip(frames: list[np.ndarray], count: int) -> np.ndarray:
    """``count`` frames evenly spaced over ``frames`` (first and last included), side by side, 4 px apart."""
    at = np.unique(np.linspace(0, len(frames) - 1, num=min(count, len(frames))).round().astype(int))
    gap = np.full((frames[0].shape[0], 4, 3), 255, np.uint8)
    return np.concatenate([x for i in at for x in (frames[i], gap)][:-1], axis=1)


def check_against_trace(result: Replay, trace: dict[str, np.ndarray], episode: int) -> None:
    """The picker's replay must equal the record: the same member and the same reward at every step."""
    at = trace["step_episode"] == episode
    n = len(result.members)
    members, rewards = trace["step_member"][at][:n], trace["step_reward"][at][:n]
    for t, (a, b, r, s) in enumerate(zip(result.members, members, result.rewards, rewards)):
        if a != b or r != s:
            raise WatchError(f"the replay departs from trace.npz at env step {t} of episode {episode}: member {a}, "
                             f"reward {r!r} replayed; member {b}, reward {s!r} recorded (other software or CPU?)")


def write_png(path: Path, image: np.ndarray) -> None:
    from PIL import Image

    with atomic_path(path, suffix=".png") as tmp:
        Image.fromarray(image).save(tmp, format="PNG")


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        loaded = load_run(args.run)
        trace = read_trace(loaded.folder)
        names = [str(n) for n in trace["members"]]
        traced = sorted(set(trace["step_episode"].tolist()))
        if args.episode not in traced:
            raise WatchError(f"--episode {args.episode}: the trace holds episodes {traced} (evaluation.trace_episodes)")
        actor = actor_of(args.actor, loaded, names)
        if args.steps is not None and args.steps < 1 or args.fps < 1 or args.stills < 1:
            raise WatchError(f"--steps {args.steps}, --fps {args.fps} and --stills {args.stills} must be >= 1")
    except WatchError as exc:
        print(f"watch: {exc}", file=sys.stderr)
        return 2
    started = time.perf_counter()
    try:
        result = replay(loaded, trace, args.episode, actor, args.steps)
        if actor.recorded:
            check_against_trace(result, trace, args.episode)
    except WatchError as exc:
        print(f"watch: {exc}", file=sys.stderr)
        return 1
    texts = banner_texts(result, names, actor)
    frames = [overlay(frame, text, member_colour(names, names[m]))
              for frame, text, m in zip(result.frames, texts, result.members)]
    out = Path(args.out or loaded.folder / f"watch-episode{args.episode}-{actor.label}.mp4")
    import imageio.v2 as imageio

    with atomic_path(out, suffix=".mp4") as tmp:
        with imageio.get_writer(tmp, fps=args.fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="error",
                                output_params=["-pix_fmt", "yuv420p"]) as writer:
            for frame in frames:
                writer.append_data(frame)
    write_png(out.with_suffix(".poster.png"), frames[len(frames) // 2])
    write_png(out.with_suffix(".stills.png"), stills_strip(frames, args.stills))
    seconds = time.perf_counter() - started
    print(f"watch: wrote {out}: {len(frames)} frames of episode {args.episode} ({actor.label}), return "
          f"{sum(result.rewards):.1f}, {seconds:.1f} s")
    return 0
