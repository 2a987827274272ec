"""The report's videos (config ``report.videos``): replayed traced episodes from the videos stage
(``python -m picker watch``, workflow/rules/videos.smk), copied beside the report. The HTML plays the mp4 with its
poster frame; the LaTeX/PDF shows the strip of stills, each frame's banner naming the acting member."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from picker import layout
from picker.report.data import ReportError

#: (kind, the layout's regex of its video path: one group per field)
_PATTERNS = tuple((kind, layout.template_regex(str(Path(template).parent), Path(template).name))
                  for template, kind in ((layout.PICKER_VIDEO, "picker"), (layout.ORACLE_VIDEO, "oracle")))


@dataclass(frozen=True)
class Video:
    """A video item of a report section: ``videos/<id>.mp4`` beside report.html, ``figures/<id>-poster.png`` and
    ``figures/<id>-stills.png`` beside the figures."""

    id: str
    title: str
    caption: str
    mp4: Path
    poster: Path
    stills: Path


def _fields(path: Path) -> tuple[str, dict[str, str]]:
    """(kind, fields) of a video path by the layout's templates; raises ReportError naming what is accepted."""
    for kind, pattern in _PATTERNS:
        match = pattern.search(path.as_posix())
        if match:
            return kind, match.groupdict()
    raise ReportError(f"--videos {path}: not a video of the layout; accepted: {layout.PICKER_VIDEO} or "
                      f"{layout.ORACLE_VIDEO} (the videos stage's outputs)")


def build_videos(paths: list[str | Path], out: Path) -> list[Video]:
    """Copy each video (and its poster and stills) into the report folder; the items, in the given order."""
    items = []
    for given in map(Path, paths):
        kind, f = _fields(given)
        extras = [given.with_suffix(extra) for extra in layout.VIDEO_EXTRAS]
        missing = [str(p) for p in [given, *extras] if not p.is_file()]
        if missing:
            raise ReportError(f"--videos: files not found: {', '.join(missing)} (run the videos target)")
        if kind == "picker":
            vid = f"video_{f['env']}_{f['scenario']}_{f['variant']}_k{f['term']}_seed{f['seed']}"
            title = f"Watch: {f['scenario']} / {f['variant']} / k={f['term']} (seed {f['seed']}, {f['env']})"
            who = (f"the picker's recorded decisions (k = {f['term']}), checked step for step against its trace.npz "
                   "as it was rendered")
        else:
            vid = f"video_{f['env']}_{f['scenario']}_oracle_seed{f['seed']}"
            title = f"Watch: {f['scenario']} / oracle (seed {f['seed']}, {f['env']})"
            who = "the oracle's recorded choices (the member of the current condition at every step), checked step for step"
        mp4, poster, stills = out / "videos" / f"{vid}.mp4", out / "figures" / f"{vid}-poster.png", \
            out / "figures" / f"{vid}-stills.png"
        for source, target in zip([given, *extras], (mp4, poster, stills)):
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)
        caption = (f"Episode 0 of the final evaluation, replayed off-screen by python -m picker watch: {who}. The "
                   "banner of each frame names the acting member in its colour (the colours of every figure), the env "
                   "step, the term and, on a switching env, the condition. The still strip shows evenly spaced frames "
                   f"of the episode; the video file is videos/{vid}.mp4 beside report.html. One run, not a statistic.")
        items.append(Video(vid, title, caption, mp4, poster, stills))
    return items
