"""Fault tests of the OpenAI-compatible provider against httpx.MockTransport."""

import httpx
import pytest

from fakes import chat_body
from saytap_eval.harness.openai_provider import OpenAIProvider, RetryPolicy
from saytap_eval.harness.providers import ChatRequest, FatalProviderError, ProviderError

REQ = ChatRequest(model="m", prompt="Input: Trot", temperature=0.5, max_tokens=64, seed=11, trial=2)


def provider(responses, sleeps=None, **kw):
    calls = []

    def handler(request: httpx.Request):
        calls.append(request)
        item = responses[min(len(calls) - 1, len(responses) - 1)]
        if isinstance(item, Exception):
            raise item
        return item

    p = OpenAIProvider("m", base_url="http://fake/v1", transport=httpx.MockTransport(handler),
                       sleep=(sleeps.append if sleeps is not None else (lambda s: None)), **kw)
    return p, calls


def test_429_with_retry_after_then_200():
    sleeps = []
    p, calls = provider([httpx.Response(429, headers={"Retry-After": "3"}), httpx.Response(200, json=chat_body("ok"))], sleeps)
    c = p.complete(REQ)
    assert c.text == "ok" and c.retries == 1 and sleeps == [3.0] and len(calls) == 2


def test_500_then_200_backs_off():
    sleeps = []
    p, calls = provider([httpx.Response(500), httpx.Response(200, json=chat_body("ok"))], sleeps)
    assert p.complete(REQ).text == "ok"
    assert len(sleeps) == 1 and 0 < sleeps[0] <= 1.0


def test_timeouts_are_retried_then_fail_the_trial():
    p, calls = provider([httpx.ReadTimeout("slow")], retry=RetryPolicy(max_attempts=3))
    with pytest.raises(ProviderError, match="timed out after 3 attempts"):
        p.complete(REQ)
    assert len(calls) == 3


def test_total_time_bound_stops_retries():
    sleeps = []
    p, calls = provider([httpx.Response(503, headers={"Retry-After": "100"})], sleeps, retry=RetryPolicy(max_total_s=10))
    with pytest.raises(ProviderError, match="HTTP 503"):
        p.complete(REQ)
    assert sleeps == [] and len(calls) == 1


def test_401_and_quota_stop_the_run_naming_model_and_url():
    p, _ = provider([httpx.Response(401, json={"error": {"message": "bad key"}})])
    with pytest.raises(FatalProviderError, match=r"model 'm' at http://fake/v1.*401"):
        p.complete(REQ)
    p, _ = provider([httpx.Response(429, json={"error": {"code": "insufficient_quota"}})])
    with pytest.raises(FatalProviderError, match="quota"):
        p.complete(REQ)


def test_400_and_404_fail_the_trial_at_once():
    for status in (400, 404):
        p, calls = provider([httpx.Response(status, text="nope")])
        with pytest.raises(ProviderError, match=f"HTTP {status}"):
            p.complete(REQ)
        assert len(calls) == 1


def test_body_that_is_not_json():
    p, _ = provider([httpx.Response(200, text="<html>gateway</html>")])
    with pytest.raises(ProviderError, match="not a chat completion"):
        p.complete(REQ)


def test_finish_reason_length_and_empty_content_come_back_as_they_are():
    p, _ = provider([httpx.Response(200, json=chat_body("Output: 0.5\nFL: 1", finish="length"))])
    assert p.complete(REQ).finish_reason == "length"
    p, _ = provider([httpx.Response(200, json=chat_body(""))])
    assert p.complete(REQ).text == ""


def test_request_carries_seed_temperature_and_prompt():
    import json

    p, calls = provider([httpx.Response(200, json=chat_body("ok"))])
    p.complete(REQ)
    body = json.loads(calls[0].content)
    assert body["seed"] == 11 and body["temperature"] == 0.5 and body["max_tokens"] == 64
    assert body["messages"] == [{"role": "user", "content": "Input: Trot"}]


def test_extra_body_goes_on_the_wire_but_never_replaces_the_requests_fields():
    import json

    p, calls = provider([httpx.Response(200, json=chat_body("ok"))], extra_body={"top_k": 40, "temperature": 9.0})
    p.complete(REQ)
    body = json.loads(calls[0].content)
    assert body["top_k"] == 40 and body["temperature"] == 0.5 and body["seed"] == 11
    assert p.describe()["extra_body"] == {"top_k": 40, "temperature": 9.0}
