"""Render a report from the shipped recordings and open it in a real headless Chromium."""

import pytest

from browser import chromium, inspect_page
from saytap_eval.cli.main import main
from saytap_eval.harness.recordings import available


@pytest.mark.skipif(chromium() is None, reason="Chromium is not installed (apt-get install chromium); .ci/run installs it")
def test_report_from_shipped_recordings_in_chromium(tmp_path):
    assert available(), "no shipped recordings in results/recordings/"
    out = tmp_path / "run"
    assert main(["run", "--interface", "all", "--no-sim", "--no-report", "--quiet", "--out", str(out)]) == 0
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    page = tmp_path / "rep" / "index.html"
    shot = tmp_path / "rep" / "screenshot.png"
    info = inspect_page(page.as_uri(), shot)
    assert info["errors"] == []
    assert len(info["images"]) >= 4
    assert all(complete and width > 0 for _, complete, width in info["images"]), info["images"]
    assert info["scripts"] == 0
    assert "saytap-eval report" in info["text"]
    assert shot.stat().st_size > 10_000


# Plays every clip of the page for a moment: its time must advance and the cursor over its raster follow it.
PLAY = """(async () => {
  const out = [];
  for (const clip of document.querySelectorAll('.clip')) {
    const v = clip.querySelector('video'), c = clip.querySelector('.cursor');
    clip.scrollIntoView();
    const row = {src: v.getAttribute('src'), preload: v.getAttribute('preload'), t0: v.currentTime, c0: c.style.left};
    try { await v.play(); } catch (e) { row.error = String(e); out.push(row); continue; }
    await new Promise(r => setTimeout(r, 1000));
    Object.assign(row, {t1: v.currentTime, duration: v.duration, width: v.videoWidth, c1: c.style.left,
                        error: v.error ? v.error.code : null});
    v.pause();
    await new Promise(r => setTimeout(r, 100));
    row.c2 = c.style.left; row.t2 = v.currentTime;
    out.push(row);
  }
  document.querySelector('.clip') && document.querySelector('.clip').scrollIntoView();
  return out;
})()"""


@pytest.mark.skipif(chromium() is None, reason="Chromium is not installed (apt-get install chromium); .ci/run installs it")
def test_the_reports_clips_load_play_and_move_the_cursor_in_chromium(tmp_path):
    pytest.importorskip("mujoco")
    from saytap_eval.sim.render.gl import choose_backend

    backend, note = choose_backend()
    if backend is None:
        pytest.skip(note)
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "6,10", "--sim-seconds", "6", "--quiet", "--out", str(out),
                 "--no-report"]) == 0
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    page = tmp_path / "rep" / "index.html"
    html = page.read_text()
    assert html.count("<video") >= 1 and 'preload="none"' in html and 'loading="lazy"' in html
    assert "<script src" not in html  # the one script is inline
    info = inspect_page(page.as_uri(), tmp_path / "rep" / "clip.png", script=PLAY)
    assert info["errors"] == []
    assert info["scripts"] == 1
    rows = info["script"]
    assert rows and len(rows) == html.count("<video"), rows
    for row in rows:
        assert row.get("error") is None, row
        assert row["preload"] == "none" and row["width"] == 320
        assert row["t1"] > row["t0"] + 0.3, row  # it plays
        moved = float(row["c1"].rstrip("%"))
        assert abs(moved - 100 * row["t1"] / row["duration"]) < 12, row  # the cursor is where the video is
        assert moved > 3, row
        assert abs(float(row["c2"].rstrip("%")) - 100 * row["t2"] / row["duration"]) < 1, row  # and stays with it
