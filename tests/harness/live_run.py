"""What the end-to-end tests against a fake server share (test_faults_server.py, test_hostile_server.py).

The servers themselves are :class:`fakes.ScriptedServer` (whole answers) and
:class:`harness.hostile.TrickleServer` (raw bytes, trickled).
"""

from __future__ import annotations

from saytap_eval.harness.providers import ChatRequest

REQ = ChatRequest(model="m", prompt="Input: Trot", temperature=0.5, max_tokens=64, seed=1, trial=0)


def live(url, out, *extra, commands="1", trials="2"):
    """``saytap-eval run`` argv against the server at ``url``: one worker, no simulation, no report, quiet."""
    return ["run", "--model", "openai/fake", "--base-url", url, "--commands", commands, "--trials", trials,
            "--concurrency", "1", "--no-sim", "--no-report", "--quiet", "--out", str(out), *extra]


def no_traceback(capsys):
    """What the test printed so far (pytest's ``capsys``), after checking that no traceback is in it."""
    printed = capsys.readouterr()
    assert "Traceback" not in printed.out + printed.err
    return printed
