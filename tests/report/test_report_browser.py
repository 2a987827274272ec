"""A real browser opens the HTML report: Debian's headless chromium screenshots it and dumps its DOM.

Checks that can fail: the screenshot is not blank (pixel spread), every embedded figure decoded
(the report's own load hook writes the counts on <body>), and the console logged no error.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from picker.report.data import load_stats
from picker.report.provenance import collect
from picker.report.render import render
from report_fixtures import write_fixture

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-logging=stderr", "--v=0", "--hide-scrollbars"]

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (apt-get install chromium)")]


def _chromium(*args: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                              text=True, timeout=120)


@pytest.fixture(scope="module")
def html(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("browser")
    fx = write_fixture(root, terms=(1, 6))
    stats = load_stats(fx["stats_dir"])
    return render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root), root / "out",
                  pdf=False)["html"]


def console_errors(stderr: str) -> list[str]:
    """Every console message of the page (chromium logs them as ``INFO:CONSOLE`` whatever their level).

    The report logs nothing, so any message (console.error, an uncaught exception, a failed load) fails.
    """
    return [line for line in stderr.splitlines() if ":CONSOLE" in line or "Uncaught" in line]


def test_screenshot_is_not_blank(html: Path, tmp_path: Path) -> None:
    shot = tmp_path / "first-screen.png"
    proc = _chromium("--window-size=1366,900", f"--screenshot={shot}", html.as_uri())
    assert shot.exists(), f"chromium wrote no screenshot (exit {proc.returncode}): {proc.stderr[-2000:]}"
    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.shape == (900, 1366)
    assert pixels.std() > 20, "screenshot looks blank"
    # The dark header band is drawn: the top rows are much darker than the page body.
    assert pixels[:60].mean() < 100 < pixels[200:].mean()
    assert not console_errors(proc.stderr), console_errors(proc.stderr)


def test_every_figure_decodes_and_console_is_clean(html: Path) -> None:
    proc = _chromium("--virtual-time-budget=5000", "--dump-dom", html.as_uri())
    body = re.search(r"<body[^>]*>", proc.stdout)
    assert body, f"no DOM dumped (exit {proc.returncode}): {proc.stderr[-2000:]}"
    total = int(re.search(r'data-images-total="(\d+)"', body.group(0)).group(1))
    loaded = int(re.search(r'data-images-loaded="(\d+)"', body.group(0)).group(1))
    assert total >= 8 and loaded == total, f"{loaded} of {total} figures decoded"
    assert not console_errors(proc.stderr), console_errors(proc.stderr)


def test_console_check_can_fail(tmp_path: Path) -> None:
    page = tmp_path / "bad.html"
    page.write_text("<html><body><script>console.error('boom'); undefinedFunction();</script></body></html>")
    proc = _chromium("--dump-dom", page.as_uri())
    assert console_errors(proc.stderr), "a page that logs errors must be caught"
