"""A hostile server, end to end (issue 23): a trickled body, escape sequences, the key echoed into every
field of the response, lone surrogates. Each run ends in a verdict or a clear exit: no traceback, no
key on disk, no trial lost, and every file written is valid UTF-8 and resumable."""

import json
import os
import time

import httpx
import pytest

from fakes import ScriptedServer, chat_body
from handwritten.answers import CORRECT_OURS
from harness.hostile import TrickleServer, chat_bytes
from harness.live_run import REQ, live, no_traceback
from saytap_eval.cli.main import main
from saytap_eval.harness.openai_provider import OpenAIProvider, RetryPolicy
from saytap_eval.harness.providers import ProviderError
from saytap_eval.harness.redact import MASK
from saytap_eval.runs.folder import read_trials

CANARY = "sk-canary-hostile-5e6f7a8b9c0d"


def every_file_is_utf8_without(tmp_path, secret):
    for root, _, files in os.walk(tmp_path):
        for name in files:
            data = open(os.path.join(root, name), "rb").read()
            if name.endswith((".json", ".jsonl", ".csv", ".html", ".md")):
                data.decode("utf-8")  # raises on a lone surrogate written as CESU-8 or any invalid byte
            assert secret.encode() not in data, name


# 4. the whole attempt has one deadline -------------------------------------------------------

@pytest.mark.parametrize("trickle_headers", [False, True])
def test_a_trickling_server_is_cut_off_at_the_timeout(trickle_headers):
    body = chat_bytes(CORRECT_OURS[1])
    # ~ 20 s in all, byte by byte: an attempt cut off at its 0.5 s deadline ends far earlier, even on a
    # loaded CI machine (a bound near the deadline itself failed there at 1.53 s)
    with TrickleServer(body, gap_s=0.05, chunk=1, trickle_headers=trickle_headers) as server:
        p = OpenAIProvider("fake", base_url=server.url, timeout_s=0.5,
                           retry=RetryPolicy(max_attempts=1, max_total_s=30))
        t0 = time.monotonic()
        with pytest.raises(ProviderError, match="timed out"):
            p.complete(REQ)
        took = time.monotonic() - t0
        p.close()
    assert took < 5.0, f"one attempt took {took:.1f} s past a 0.5 s timeout (the whole body takes ~20 s)"


def test_a_fast_body_within_the_timeout_is_read_whole():
    body = chat_bytes(CORRECT_OURS[1])
    with TrickleServer(body, gap_s=0.0, chunk=64) as server:
        p = OpenAIProvider("fake", base_url=server.url, timeout_s=5)
        assert p.complete(REQ).text == CORRECT_OURS[1]
        p.close()


def test_a_body_larger_than_the_cap_is_a_failed_trial_not_a_memory_error(monkeypatch):
    import saytap_eval.harness.openai_provider as op

    monkeypatch.setattr(op, "MAX_BODY_BYTES", 1000)
    transport = httpx.MockTransport(lambda request: httpx.Response(200, content=b"x" * 5000))
    p = OpenAIProvider("m", base_url="http://fake/v1", transport=transport, sleep=lambda s: None)
    with pytest.raises(ProviderError, match="larger than"):
        p.complete(REQ)


def test_retry_after_zero_still_waits_a_minimal_backoff():
    slept = []
    answers = iter([httpx.Response(503, headers={"Retry-After": "0"}), httpx.Response(200, json=chat_body("x"))])
    p = OpenAIProvider("m", base_url="http://fake/v1", transport=httpx.MockTransport(lambda r: next(answers)),
                       sleep=slept.append)
    p.complete(REQ)
    assert slept and slept[0] >= 0.1  # not a tight loop


# 1. one sanitizer for everything that came from outside --------------------------------------

def test_sanitize_masks_every_string_and_makes_it_storable():
    from saytap_eval.harness.redact import sanitize

    raw = {"model": f"echo Bearer {CANARY}", "usage": {"note": [f"Authorization: Bearer {CANARY}", 3]},
           f"key {CANARY}": "\ud800lone"}
    out = sanitize(raw, [CANARY])
    blob = json.dumps(out, ensure_ascii=False)
    assert CANARY not in blob and MASK in blob
    blob.encode("utf-8")  # no lone surrogate left
    assert out["usage"]["note"][1] == 3


def _echo_everywhere(body, headers):
    auth = headers.get("Authorization")
    return {"model": f"fake ({auth})", "choices": [{"message": {"role": "assistant", "content": CORRECT_OURS[1]},
                                                    "finish_reason": f"stop {auth}"}],
            "usage": {"prompt_tokens": 5, "echo": auth, "nested": {"deeper": [auth]}}, "system_fingerprint": auth}


def test_metadata_echo_of_the_key_never_reaches_disk(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SAYTAP_CANARY_KEY", CANARY)
    monkeypatch.chdir(tmp_path)  # --record writes under ./results/recordings
    out = tmp_path / "run"
    with ScriptedServer([(200, {}, _echo_everywhere)]) as server:
        code = main(live(server.url, out, "--api-key-env", "SAYTAP_CANARY_KEY", "--record") + ["--no-report"])
        assert server.headers[0]["Authorization"] == f"Bearer {CANARY}"
    assert code == 0
    printed = no_traceback(capsys)
    assert CANARY not in printed.out + printed.err
    recs = [r.to_dict() for r in read_trials(out)]
    assert len(recs) == 2 and all(r["verdict"] == "correct" for r in recs)
    assert MASK in recs[0]["model_id"] and MASK in recs[0]["finish_reason"] and MASK in str(recs[0]["usage"])
    every_file_is_utf8_without(tmp_path, CANARY)


def _surrogates(body, headers):
    # valid JSON, but "\ud800" is a lone surrogate: no UTF-8 file can hold it as it is
    return ('{"model": "fake\\udfff", "choices": [{"message": {"role": "assistant", "content": '
            + json.dumps(CORRECT_OURS[1])[:-1] + '\\nnote \\ud800"}, "finish_reason": "stop\\udc00"}], '
            '"usage": {"x\\ud801": "\\udbff"}}')


def test_lone_surrogates_are_stored_as_valid_utf8_and_the_run_resumes(tmp_path, capsys):
    out = tmp_path / "run"
    ok = (200, {}, chat_body(CORRECT_OURS[1]))
    with ScriptedServer([(200, {}, _surrogates), (400, {}, "\ud800 oops \x1b[2J")]) as server:
        code = main(live(server.url, out, trials="2"))
        assert code == 0
        no_traceback(capsys)
        recs = [r.to_dict() for r in read_trials(out)]
        assert [r["status"] for r in recs][0] == "ok" and recs[0]["verdict"] == "correct"
        assert "\ufffd" in recs[0]["raw_text"]
        every_file_is_utf8_without(tmp_path, CANARY)
        server.script[:] = [ok]
        assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 0
    no_traceback(capsys)
    assert len(read_trials(out)) >= 2
    every_file_is_utf8_without(tmp_path, CANARY)


def test_escape_sequences_in_an_error_body_are_escaped_on_the_terminal(tmp_path, capsys):
    evil = "error: \x1b]0;pwned\x07\x1b[2J\x1b[31mred\x9b"  # raw bytes, not JSON escapes
    with ScriptedServer([(400, {}, evil)]) as server:
        assert main(live(server.url, tmp_path / "r")) == 3
    err = no_traceback(capsys).err
    assert "\x1b" not in err and "\x07" not in err and "\x9b" not in err
    assert "\\x1b" in err  # shown, escaped, not swallowed
