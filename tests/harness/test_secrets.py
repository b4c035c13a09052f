"""A canary API key goes through a run that meets 500 and 401 answers: it appears nowhere."""

import os

from fakes import ScriptedServer
from saytap_eval.cli.main import main

CANARY = "sk-canary-7f3a9c1e5b2d4680"


def test_canary_key_never_reaches_disk_or_output(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SAYTAP_CANARY_KEY", CANARY)
    out = tmp_path / "run"
    script = [(500, {"Retry-After": "0"}, {"error": "boom"}), (401, {}, {"error": {"message": "invalid key"}})]
    with ScriptedServer(script) as server:
        code = main(["run", "--model", "openai/fake", "--base-url", server.url, "--api-key-env", "SAYTAP_CANARY_KEY",
                     "--commands", "1", "--trials", "2", "--concurrency", "1", "--no-sim", "--no-report", "--out", str(out)])
    assert code == 3
    assert server.headers and server.headers[0]["Authorization"] == f"Bearer {CANARY}"  # it was really sent
    printed = capsys.readouterr()
    assert "refused the credentials" in printed.err and "openai/fake" not in CANARY
    assert CANARY not in printed.out + printed.err
    for root, _, files in os.walk(tmp_path):
        for name in files:
            assert CANARY not in open(os.path.join(root, name), errors="replace").read(), name
