"""Throughput measured on one core, and the job time limits derived from it.

Every rule's sbatch limits (``--time`` = runtime, ``--mem`` = mem_mb, ``--cpus-per-task`` = threads)
come from these numbers, so smoke, default and paper scale all get limits that fit. One source
for every stage (picker/workflow.py, Stages).

Throughput: AntBulletEnv-v0 (the heaviest env here; Pendulum and the other pybullet envs step
faster), one dedicated core, torch 1 thread. Sources: bench/bench_train.py, bench/bench_picker.py
and shared/paper/NOTES.md's uncontended measurements (PPO ~830 fps, TRPO ~930, SAC 100-120, SAC 77
with the other core busy; member forward + env step ~1,450/s). On a node shared with other jobs
throughput drops (bench_picker at load 10 on 2 cores: raw env 767 steps/s instead of ~2,200):
the margin covers a node about half as fast as measured.
"""

from __future__ import annotations

#: Training env steps per second by algorithm, learning plus SB3's own overhead. A2C, DDPG, TD3 and TQC:
#: measured for issue 12 on AntBulletEnv-v0 with SB3's defaults (the `paper` preset), one env, torch 1
#: thread, the process pinned to one core (taskset), process CPU time of model.learn() over 4,000 (A2C),
#: 2,000 (DDPG, TD3) and 1,500 (TQC) steps after a 200-step warm-up: A2C 564, DDPG 70, TD3 66, TQC 31-32.
#: SAC measured the same way in that session gave 56-64, below the 90 above (the other core was busy),
#: so these four figures are on the slow side; slow is the safe side for a time limit.
TRAIN_FPS = {"ppo": 800, "trpo": 900, "sac": 90, "a2c": 550, "ddpg": 70, "td3": 65, "tqc": 30}
#: Evaluation env steps per second of a sub-policy checkpoint (SB3's evaluate_policy: predict + env step).
EVAL_FPS = 1200
#: Evaluation env steps per second of a picker's greedy curve points and final evaluation and of the
#: baselines (this project's loop: one member forward + env step, a Q forward per decision). Measured
#: in the default run: 1,429-1,726 steps/s with trained members, two jobs side by side on 2 cores.
PICKER_EVAL_FPS = 1400
#: Picker training env steps per second, keyed by the smallest picking term they apply to (one TD
#: update per decision, so longer terms run faster). Measured with the fused update and trained members
#: (quick-budget scenario, 6,000 steps, the machine's other core busy): k=1 519, k=3 1,006, k=6 1,292,
#: k=12 1,433; the reference update runs ~1.5x slower at k=1 (351), which the 2x margin still covers.
PICKER_TRAIN_FPS = {1: 520, 3: 1000, 6: 1250, 9: 1400}
#: Seconds of start-up every job pays: interpreter, torch/SB3/pybullet imports, env creation
#: (smoke jobs measured 5-10 s of wall time beyond training and evaluation under load).
STARTUP_S = 30
#: Time limit = (start-up + expected seconds) x RUNTIME_MARGIN, at least RUNTIME_FLOOR minutes.
RUNTIME_MARGIN = 2.0
RUNTIME_FLOOR = 5


def runtime_minutes(seconds: float, margin: float = RUNTIME_MARGIN, floor: int = RUNTIME_FLOOR) -> int:
    """sbatch-style time limit: (``STARTUP_S`` + expected seconds) times ``margin``, in whole minutes, at least ``floor``."""
    return max(floor, int(margin * (STARTUP_S + seconds) / 60) + 1)


def picker_train_fps(term: int) -> int:
    """Expected picker training env steps/s at picking term ``term``."""
    return PICKER_TRAIN_FPS[max(k for k in PICKER_TRAIN_FPS if k <= term)]
