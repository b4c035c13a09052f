"""The HTML report: built from run folders, escapes model text, works offline, compares runs."""

import re
from dataclasses import replace

from fakes import FakeProvider
from saytap_eval.harness.config import default_config
from saytap_eval.harness.outputs import write_outputs
from saytap_eval.harness.providers import Completion
from saytap_eval.harness.run import sample_all
from saytap_eval.report import write_report

CFG = replace(default_config(), interfaces=("ours", "gait"), commands=(1, 6, 10, 20, 26), trials=3, simulate=False)


class Hostile(FakeProvider):
    """HAND-WRITTEN hostile answers: model text that tries to inject markup."""

    def complete(self, request):
        if request.trial == 1:
            return Completion(text="<script>alert('x')</script><img src=x onerror=alert(1)> Output: 0.5")
        return super().complete(request)


def make_run(path, provider):
    recs = sample_all(CFG, path, provider)
    write_outputs(path, recs, {"identity": CFG.identity(), "provider": provider.describe(), "toolkit_version": "test"})
    return path


def test_report_escapes_model_text_and_loads_nothing_external(tmp_path):
    run = make_run(tmp_path / "run", Hostile())
    page = write_report([run], tmp_path / "rep")
    html = page.read_text()
    assert "<script>" not in html and "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;" in html
    assert "onerror=alert" not in html.replace("&lt;img src=x onerror=alert(1)&gt;", "")
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (page.parent / src).is_file(), src


def test_report_holds_provenance_accuracy_and_wrong_answers(tmp_path):
    page = write_report([make_run(tmp_path / "run", FakeProvider())], tmp_path / "rep")
    html = page.read_text()
    for needle in ("Provenance", "temperature", "prompt_versions", "Incorrect and unreadable", "accuracy.png",
                   "templates_r0_ours.png", "paper (GPT-4)"):
        assert needle in html, needle


def test_two_runs_side_by_side(tmp_path):
    a = make_run(tmp_path / "a", FakeProvider())
    b = make_run(tmp_path / "b", Hostile())
    html = write_report([a, b], tmp_path / "rep").read_text()
    assert html.count("<h2>Run:") == 2 and "templates_r1_gait.png" in html
