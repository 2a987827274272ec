"""A real browser opens the HTML report: Debian's headless chromium screenshots it and dumps its DOM.

Checks that can fail: the screenshot is not blank (pixel spread), every embedded figure decoded
(the report's own load hook writes the counts on <body>), and the console logged no error. What a reader
sees at 1280x800: a probe script, added to a copy of the page (the report itself carries none), measures
the verdict board's place, the page's width, and loads every figure, poster and video.
"""

from __future__ import annotations

import html as html_lib
import json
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
from report_fixtures import write_fixture, write_videos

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
    fx = write_fixture(root, terms=(1, 6), headlines=8)  # the default run's 8 headline claims
    stats = load_stats(fx["stats_dir"])
    return render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root), root / "out",
                  pdf=False, videos=write_videos(root))["html"]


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


#: measures, once the page and every figure, poster and video have loaded, what a reader sees; writes it as JSON
#: on <body data-probe>
PROBE = """<script>
window.addEventListener("load", function () {
  var out = {innerWidth: window.innerWidth, scrollWidth: document.documentElement.scrollWidth};
  var board = document.getElementById("verdicts");
  out.boardBottom = board ? board.getBoundingClientRect().bottom + window.scrollY : null;
  var wrap = board ? board.querySelector(".tablewrap") : null;
  out.boardTable = wrap ? [wrap.scrollWidth, wrap.clientWidth] : null;
  out.overflowing = Array.prototype.slice.call(document.querySelectorAll("body *")).filter(function (e) {
    var r = e.getBoundingClientRect();
    return r.width > 0 && r.right > window.innerWidth + 0.5 && !e.closest(".tablewrap, pre");
  }).slice(0, 5).map(function (e) { return e.tagName + (e.id ? "#" + e.id : ""); });
  out.images = Array.prototype.slice.call(document.images).map(function (i) {
    return [i.getAttribute("data-figure") || i.alt, i.complete && i.naturalWidth > 0]; });
  out.videos = [];
  var videos = Array.prototype.slice.call(document.querySelectorAll("video"));
  var pending = 2 * videos.length;
  function write() { document.body.setAttribute("data-probe", JSON.stringify(out)); }
  function done() { if (--pending === 0) write(); }
  if (!pending) { write(); return; }
  videos.forEach(function (v) {
    var rec = {id: v.getAttribute("data-video"), poster: null, video: null};
    out.videos.push(rec);
    var poster = new Image();
    poster.onload = function () { rec.poster = poster.naturalWidth > 0; done(); };
    poster.onerror = function () { rec.poster = false; done(); };
    poster.src = v.poster;
    var failed = function () { if (rec.video === null) { rec.video = false; done(); } };
    v.addEventListener("loadeddata", function () { if (rec.video === null) { rec.video = v.videoWidth > 0; done(); } });
    v.addEventListener("error", failed);
    v.querySelectorAll("source").forEach(function (s) { s.addEventListener("error", failed); });
    v.preload = "auto"; v.muted = true; v.load();
  });
});
</script>"""


def probe(page: Path, width: int = 1280, height: int = 800) -> tuple[dict, subprocess.CompletedProcess]:
    """Open a copy of ``page`` with :data:`PROBE` added (beside it, so its relative video paths resolve) at
    ``width`` x ``height``; return what the probe measured and chromium's run."""
    copy = page.with_name("probe-" + page.name)
    copy.write_text(page.read_text().replace("</body>", PROBE + "</body>", 1))
    for _ in range(3):  # on a loaded machine the videos may not decode within the budget: look again
        proc = _chromium(f"--window-size={width},{height}", "--virtual-time-budget=20000", "--dump-dom",
                         copy.as_uri())
        found = re.search(r'data-probe="([^"]*)"', proc.stdout)
        if found:
            break
    assert found, f"the probe wrote nothing (exit {proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(html_lib.unescape(found.group(1))), proc


def test_first_screen_shows_the_verdict_board_and_nothing_overflows(html: Path, tmp_path: Path) -> None:
    seen, proc = probe(html)
    assert seen["innerWidth"] == 1280
    assert seen["boardBottom"] is not None and seen["boardBottom"] <= 800, (
        f"the verdict board ends at {seen['boardBottom']} px, below the first 800 px screen")
    assert seen["scrollWidth"] <= seen["innerWidth"], f"page {seen['scrollWidth']} px wide: {seen['overflowing']}"
    assert not seen["overflowing"], seen["overflowing"]
    scroll, client = seen["boardTable"]
    assert scroll <= client, f"the verdict board needs {scroll} px in {client} px: it scrolls sideways"
    assert not console_errors(proc.stderr), console_errors(proc.stderr)
    # what the reader sees: the screenshot of the first screen shows the board (kept for a look under tmp_path)
    shot = tmp_path / "first-screen-1280.png"
    _chromium("--window-size=1280,800", f"--screenshot={shot}", html.as_uri())
    assert Image.open(shot).size == (1280, 800)


def test_every_figure_poster_and_video_loads(html: Path) -> None:
    seen, _ = probe(html)
    assert len(seen["images"]) >= 8 and all(ok for _, ok in seen["images"]), seen["images"]
    assert len(seen["videos"]) == 2, seen["videos"]
    for video in seen["videos"]:
        assert video["poster"] and video["video"], f"video {video['id']} did not load: {video}"


def test_probe_can_fail(tmp_path: Path) -> None:
    page = tmp_path / "wide.html"
    page.write_text('<html><body><div style="width:2000px">wide</div><img src="missing.png">'
                    '<video data-video="gone" poster="missing.png"><source src="gone.mp4" type="video/mp4"></video>'
                    '</body></html>')
    seen, _ = probe(page)
    assert seen["scrollWidth"] > seen["innerWidth"] and seen["boardBottom"] is None
    assert seen["images"] == [["", False]] and seen["videos"] == [{"id": "gone", "poster": False, "video": False}]
