"""Faults of a live server, end to end through `saytap-eval run` against the fake HTTP server in tests/fakes.py.

Odd answers, endpoints that never answer, stalls, echoed secrets, a key revoked mid-run, truncated
answers: each ends in a verdict or a clear exit, no trial is lost, no key is written, no traceback.
"""

import json
import os
import time
from dataclasses import replace

import httpx
import pytest

from fakes import ScriptedServer, chat_body
from handwritten.answers import CORRECT_OURS, TROT, ours
from harness.live_run import REQ, live, no_traceback
from saytap_eval.cli.main import main
from saytap_eval.harness.openai_provider import OpenAIProvider, RetryPolicy, content_text
from saytap_eval.harness.providers import Completion, Provider, ProviderError
from saytap_eval.harness.run import STOP_AFTER_FAILURES, RunFailed, sample_all
from saytap_eval.runs.config import default_config
from saytap_eval.runs.folder import RAW_TEXT_CAP, REASON_CAP, read_trials

CANARY = "sk-canary-echo-91b2c3d4e5f60718"


def records(out):
    return [r.to_dict() for r in read_trials(out)]


# 1. odd answers -------------------------------------------------------------------------------

def test_content_parts_are_joined_and_other_content_is_a_noanswer():
    assert content_text([{"type": "text", "text": "Output: 0.5\n"}, {"type": "text", "text": "FL: 1"}]) == \
        ("Output: 0.5\nFL: 1", None)
    assert content_text(None) == ("", None)
    for odd in (123, 1.5, {"text": "x"}, True, [{"type": "image_url"}]):
        text, reason = content_text(odd)
        assert text == "" and reason


def test_a_server_sending_numbers_or_parts_loses_no_trial(tmp_path, capsys):
    answer = CORRECT_OURS[1]
    parts = [{"type": "text", "text": answer[:30]}, {"type": "text", "text": answer[30:]}]
    odd = {"model": "fake", "choices": [{"message": {"role": "assistant", "content": 123}, "finish_reason": "stop"}]}
    parted = {"model": "fake", "choices": [{"message": {"role": "assistant", "content": parts},
                                            "finish_reason": "stop"}]}
    with ScriptedServer([(200, {}, odd), (200, {}, parted)]) as server:
        assert main(live(server.url, tmp_path / "r")) == 0
    no_traceback(capsys)
    recs = sorted(records(tmp_path / "r"), key=lambda r: r["trial"])
    assert [r["status"] for r in recs] == ["ok", "ok"]
    by_text = {r["raw_text"]: r for r in recs}
    assert by_text[""]["verdict"] == "noanswer" and "int, not text" in by_text[""]["reason"]
    assert by_text[answer]["verdict"] == "correct"


def test_a_provider_bug_is_an_error_trial_not_a_crash(tmp_path):
    class Buggy(Provider):
        name = "buggy"

        def complete(self, request):
            if request.trial == 1:
                raise RuntimeError("boom")
            return Completion(text=ours(0.5, TROT))

    cfg = replace(default_config(), commands=(4,), trials=3, simulate=False)
    recs = sample_all(cfg, tmp_path / "r", Buggy())
    assert sorted(r["status"] for r in recs) == ["error", "ok", "ok"]
    assert "internal error in provider buggy: RuntimeError: boom" in [r for r in recs if r["status"] == "error"][0]["error"]


# 3. exit status tells failure apart; no pointless retries -------------------------------------

def test_404_on_every_request_exits_3_with_a_summary_and_is_not_retried(tmp_path, capsys):
    with ScriptedServer([(404, {}, {"error": "no such model"})]) as server:
        code = main(live(server.url, tmp_path / "r", commands="1-3", trials="5"))
        sent = len(server.requests)
    assert code == 3
    err = no_traceback(capsys).err
    assert f"the first {STOP_AFTER_FAILURES} trials all failed" in err and "HTTP 404" in err
    # one request per trial (no retries), then the run stops; the one worker may have begun one more
    assert STOP_AFTER_FAILURES <= sent <= STOP_AFTER_FAILURES + 1
    # every finished trial is kept; a request still in flight when the run stopped is not a trial yet
    assert STOP_AFTER_FAILURES <= len(records(tmp_path / "r")) <= sent


def test_a_short_run_whose_every_trial_failed_exits_3(tmp_path, capsys):
    with ScriptedServer([(400, {}, {"error": "bad request"})]) as server:
        assert main(live(server.url, tmp_path / "r")) == 3
        assert len(server.requests) == 2
    assert "all 2 trials failed in the tool (2 x " in no_traceback(capsys).err


def test_nothing_listening_stops_the_run(tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again: nothing listens there
    fast = RetryPolicy(max_attempts=2, base_delay_s=0.01, max_total_s=5)
    provider = OpenAIProvider("fake", base_url=f"http://127.0.0.1:{port}/v1", retry=fast)
    cfg = replace(default_config(), commands=(1, 2, 3), trials=5, simulate=False, concurrency=2)
    with pytest.raises(RunFailed, match=r"trials all failed in the tool.*connection error"):
        sample_all(cfg, tmp_path / "r", provider)
    assert STOP_AFTER_FAILURES <= len(records(tmp_path / "r")) < 15


@pytest.mark.parametrize("url", ["notaurl", "ftp://example.com/v1", "http://"])
def test_an_invalid_base_url_is_exit_2_before_any_request(tmp_path, capsys, url):
    assert main(live(url, tmp_path / "r")) == 2
    assert "--base-url" in no_traceback(capsys).err
    assert not (tmp_path / "r").exists()


def test_an_unusable_url_inside_the_provider_stops_at_once():
    calls = []

    def handler(request):
        calls.append(request)
        raise httpx.UnsupportedProtocol("no scheme")

    p = OpenAIProvider("m", base_url="http://fake/v1", transport=httpx.MockTransport(handler), sleep=lambda s: None)
    from saytap_eval.harness.providers import FatalProviderError
    with pytest.raises(FatalProviderError, match="URL cannot be used"):
        p.complete(REQ)
    assert len(calls) == 1


# 5. secrets -----------------------------------------------------------------------------------

def _echo_headers(body, headers):
    echoed = {"Authorization": headers.get("Authorization"), **headers}
    return {"error": {"message": f"bad request; you sent {json.dumps(echoed)}"}}


def _echo_in_answer(body, headers):
    return chat_body(f"Your header was {headers.get('Authorization')}\n" + CORRECT_OURS[1])


def test_an_echoing_server_never_gets_the_key_onto_disk_or_screen(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SAYTAP_CANARY_KEY", CANARY)
    out = tmp_path / "run"
    with ScriptedServer([(400, {}, _echo_headers), (200, {}, _echo_in_answer)]) as server:
        code = main(live(server.url, out, "--api-key-env", "SAYTAP_CANARY_KEY") + ["--no-report"])
        assert server.headers[0]["Authorization"] == f"Bearer {CANARY}"  # it was really sent, and echoed
    assert code == 0
    printed = no_traceback(capsys)
    assert CANARY not in printed.out + printed.err
    recs = {r["status"]: r for r in records(out)}
    assert "[redacted]" in recs["error"]["error"] and "[redacted]" in recs["ok"]["raw_text"]
    assert recs["ok"]["verdict"] == "correct"
    for root, _, files in os.walk(tmp_path):
        for name in files:
            assert CANARY not in open(os.path.join(root, name), errors="replace").read(), name
    from saytap_eval.report import write_report
    page = write_report([out], tmp_path / "rep")
    assert CANARY not in page.read_text()


def test_openai_key_goes_only_to_openai_unless_named(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OPENAI_API_KEY", CANARY)
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1]))]) as server:
        assert main(live(server.url, tmp_path / "a")) == 0
        assert all("Authorization" not in h for h in server.headers)
        assert main(live(server.url, tmp_path / "b", "--api-key-env", "OPENAI_API_KEY")) == 0
        assert server.headers[-1]["Authorization"] == f"Bearer {CANARY}"
    from saytap_eval.harness.providers import openai_key_env
    assert openai_key_env("https://api.openai.com/v1", None) == "OPENAI_API_KEY"
    assert openai_key_env("http://127.0.0.1:8000/v1", None) is None


# 11. timeout ----------------------------------------------------------------------------------

def test_a_stalled_server_costs_at_most_the_trial_budget():
    with ScriptedServer([(200, {}, chat_body("late"))], delay_s=5) as server:
        p = OpenAIProvider("fake", base_url=server.url, timeout_s=0.3,
                           retry=RetryPolicy(max_attempts=6, base_delay_s=0.05, max_total_s=1.0))
        t0 = time.monotonic()
        with pytest.raises(ProviderError, match="timed out after"):
            p.complete(REQ)
        took = time.monotonic() - t0
        p.close()
    assert took < 1.6  # the per-trial budget, not attempts x timeout


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "1e9", "soon"])
def test_bad_timeout_is_exit_2(tmp_path, capsys, value):
    try:
        code = main(live("http://127.0.0.1:9/v1", tmp_path / "r", "--timeout", value))
    except SystemExit as exc:  # not a number at all: argparse's own usage error, also exit 2
        code = exc.code
    assert code == 2
    assert "--timeout" in no_traceback(capsys).err
    assert not (tmp_path / "r").exists()


def test_timeout_reaches_the_provider(tmp_path):
    from saytap_eval.harness.providers import OpenAIOptions, get_spec

    p = get_spec("openai").make("m", OpenAIOptions(base_url="http://127.0.0.1:9/v1", timeout="2.5"))
    assert p.timeout_s == 2.5 and p.retry.max_total_s == 180.0
    p.close()


# 13. caps -------------------------------------------------------------------------------------

def test_a_huge_answer_is_stored_capped_with_a_short_reason(tmp_path):
    class Huge(Provider):
        name = "huge"

        def complete(self, request):
            return Completion(text="FL: " + "1" * 5_000_000 + "\nFR: 1\nRL: 1\nRR: 1\nOutput: 0.5")

    cfg = replace(default_config(), commands=(1,), trials=1, simulate=False)
    [rec] = sample_all(cfg, tmp_path / "r", Huge())
    assert len(rec["raw_text"]) == RAW_TEXT_CAP and rec["raw_truncated"] is True
    assert rec["verdict"] == "noanswer" and len(rec["reason"]) < REASON_CAP + 60
    assert (tmp_path / "r" / "responses.jsonl").stat().st_size < 2 * RAW_TEXT_CAP


# 14. a key revoked mid-run; truncated answers; progress ---------------------------------------

def test_401_after_served_answers_keeps_them(tmp_path, capsys):
    ok = (200, {}, chat_body(CORRECT_OURS[1]))
    out = tmp_path / "r"
    with ScriptedServer([ok, ok, ok, (401, {}, {"error": {"message": "key revoked"}})]) as server:
        code = main(live(server.url, out, "--api-key-env", "SAYTAP_NO_SUCH_KEY", trials="5"))
        assert code == 3
        err = no_traceback(capsys).err
        assert "refused" in err and "kept" in err
        recs = records(out)
        assert [r["status"] for r in recs] == ["ok"] * 3 and all(r["verdict"] == "correct" for r in recs)
        server.script[:] = [ok]  # the key is fixed; resume needs only the folder (item 7)
        server.requests.clear()
        assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 0
        assert len(server.requests) == 2
    assert sorted(r["trial"] for r in records(out)) == [0, 1, 2, 3, 4]


def test_finish_reason_length_is_counted_as_truncated(tmp_path, capsys):
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1], finish="length")),
                         (200, {}, chat_body(CORRECT_OURS[1]))]) as server:
        assert main(live(server.url, tmp_path / "r", trials="3")) == 0
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["interfaces"]["ours"]["truncated"] == 1


def test_progress_starts_before_the_first_answer(tmp_path):
    seen = []

    class Slow(Provider):
        name = "slow"

        def complete(self, request):
            seen.append(("request", len(calls)))
            return Completion(text=ours(0.5, TROT))

    calls = []
    cfg = replace(default_config(), commands=(4,), trials=2, simulate=False, concurrency=1)
    sample_all(cfg, tmp_path / "r", Slow(), progress=lambda done, total: calls.append((done, total)))
    assert calls[0] == (0, 2) and calls[-1] == (2, 2)


def test_help_lists_exit_codes_without_markup(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = capsys.readouterr().out
    assert "exit status:" in text and "130" in text and "``" not in text


@pytest.mark.parametrize("concurrency", [1, 3])
def test_the_stop_rule_holds_when_the_main_thread_is_slow(tmp_path, concurrency):
    # A busy machine, made deterministic: the main thread takes 20 ms to judge each result. A worker
    # that did not wait for the verdict would have sent far more requests by the time the rule fires.
    sent = []

    class Refused(Provider):
        name = "refused"

        def complete(self, request):
            sent.append(request.seed)
            raise ProviderError("HTTP 404: no such model")

    cfg = replace(default_config(), commands=(1, 2, 3, 4), trials=5, simulate=False, concurrency=concurrency)
    with pytest.raises(RunFailed, match=f"the first {STOP_AFTER_FAILURES} trials all failed"):
        sample_all(cfg, tmp_path / "r", Refused(), progress=lambda done, total: time.sleep(0.02))
    # each worker may have one request in flight when the tenth failure is judged, no more
    assert STOP_AFTER_FAILURES <= len(sent) <= STOP_AFTER_FAILURES + concurrency - 1
    assert STOP_AFTER_FAILURES <= len(records(tmp_path / "r")) <= len(sent)
