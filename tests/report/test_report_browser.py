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
