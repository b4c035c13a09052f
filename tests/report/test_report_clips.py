"""Clips in the report (issue 24): the answer at a glance, readable provenance, clips or the line saying why not."""

import json
import re

import pytest

from saytap_eval.cli.main import main
from saytap_eval.paths import policy_dir
from saytap_eval.runs.folder import read_clips

pytest.importorskip("mujoco")
needs_controller = pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller")


def _run(tmp_path, *extra):
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "10", "--sim-seconds", "2", "--no-reference", "--quiet",
                 "--out", str(out), "--no-report", *extra]) == 0
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    return out, (tmp_path / "rep" / "index.html").read_text()


@needs_controller
def test_without_a_gl_backend_the_report_says_so_in_one_line_and_has_everything_else(tmp_path, monkeypatch):
    monkeypatch.setattr("saytap_eval.experiment.clips.choose_backend",
                        lambda: (None, "no OpenGL backend for offscreen rendering (egl: none; osmesa: none)"))
    out, html = _run(tmp_path)
    index = json.loads((out / "clips" / "clips.json").read_text())
    assert index["status"] == "unavailable" and index["clips"] == []
    assert html.count("no clips: no OpenGL backend") == 1
    for needle in ("The answer at a glance", "accuracy.png", "templates_r0_ours.png", "Provenance"):
        assert needle in html
    assert "<video" not in html and "<script>" not in html


@needs_controller
def test_no_clips_skips_rendering(tmp_path):
    out, html = _run(tmp_path, "--no-clips")
    assert not (out / "clips").exists() and read_clips(out) == {}
    assert "<video" not in html and "clips of the closed loop" not in html


def test_glance_and_provenance_rows(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "1,10", "--no-sim", "--quiet", "--out", str(out),
                 "--no-report"]) == 0
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    html = (tmp_path / "rep" / "index.html").read_text()
    glance = html[html.index("The answer at a glance"):html.index("Accuracy (the paper")]
    assert "<b>ours</b>" in glance and "95% CI" in glance and "not executed" in glance
    prov = html[html.index("<h3>Provenance</h3>"):html.index("<h3>Templates produced")]
    assert "recorded_with.model" in prov and "recorded_with.gguf_sha256" in prov
    assert not re.search(r"\{&#39;", prov), "a raw Python dict in the provenance"
    assert "/work/" not in prov and str(tmp_path) not in prov  # no absolute paths of the machine that ran it
