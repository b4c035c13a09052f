"""A fuzzed server behind the real provider and the real trial writer (issue 23 item 7): whatever the
body, a trial is recorded (ok or error), the key is nowhere in it, and its line is valid UTF-8."""

import json
from dataclasses import replace

import httpx
from hypothesis import given
from hypothesis import strategies as st

from fuzz.strategies import CANARY, FEW, FUZZ, json_values, texts
from saytap_eval.harness.base import Completion, Provider
from saytap_eval.harness.openai_provider import OpenAIProvider, RetryPolicy
from saytap_eval.harness.providers import ChatRequest, FatalProviderError, ProviderError
from saytap_eval.harness.run import sample_all
from saytap_eval.runs.config import default_config
from saytap_eval.runs.folder import read_trials

REQ = ChatRequest(model="m", prompt="Input: Trot", temperature=0.5, max_tokens=64, seed=1, trial=0)


def chat(content, **fields):
    body = {"model": "fake", "choices": [{"message": {"role": "assistant", "content": content},
                                          "finish_reason": "stop"}], "usage": {}}
    body.update(fields)
    return body


bodies = st.one_of(
    json_values.map(lambda v: json.dumps(v).encode()),
    st.binary(max_size=200),
    st.builds(lambda c, f: json.dumps(chat(c, **f)).encode(), json_values,
              st.dictionaries(st.sampled_from(["model", "usage", "system_fingerprint", "choices"]), json_values, max_size=3)),
)
statuses = st.sampled_from([200, 200, 200, 400, 404, 418, 500, 503, 429])


@given(status=statuses, body=bodies, retry_after=st.sampled_from([None, "0", "-1", "nan", "1e9", "soon"]))
@FUZZ
def test_any_response_is_a_completion_or_a_clear_error(monkeypatch, status, body, retry_after):
    monkeypatch.setenv("SAYTAP_FUZZ_KEY", CANARY)
    headers = {"Retry-After": retry_after} if retry_after else {}
    echoed = body.replace(b"ECHO", f"Bearer {CANARY}".encode())
    transport = httpx.MockTransport(lambda r: httpx.Response(status, headers=headers, content=echoed))
    p = OpenAIProvider("m", base_url="http://fake/v1", api_key_env="SAYTAP_FUZZ_KEY", transport=transport,
                       sleep=lambda s: None, retry=RetryPolicy(max_attempts=2, max_total_s=5))
    try:
        comp = p.complete(REQ)
    except (ProviderError, FatalProviderError) as exc:
        assert CANARY not in str(exc)
        return
    blob = json.dumps([comp.text, comp.finish_reason, comp.usage, comp.model_id], ensure_ascii=False)
    blob.encode("utf-8")
    assert CANARY not in blob


class Hostile(Provider):
    """Answers each trial with fields drawn by hypothesis, the key spliced in anywhere."""

    name = "hostile"

    def __init__(self, draws):
        self.draws = draws

    def describe(self):
        return {"provider": self.name, "api_key_env": "SAYTAP_FUZZ_KEY"}

    def complete(self, request):
        text, finish, usage, model = self.draws[request.trial % len(self.draws)]
        return Completion(text=text, finish_reason=finish, usage=usage, model_id=model)


@given(draws=st.lists(st.tuples(texts, st.one_of(st.none(), texts, json_values), json_values, st.one_of(texts, json_values)),
                      min_size=1, max_size=3))
@FEW
def test_no_trial_is_lost_and_no_key_is_written(tmp_path_factory, monkeypatch, draws):
    monkeypatch.setenv("SAYTAP_FUZZ_KEY", CANARY)
    out = tmp_path_factory.mktemp("r") / "run"
    cfg = replace(default_config(), commands=(1,), trials=3, simulate=False, concurrency=1)
    sample_all(cfg, out, Hostile(draws))
    data = (out / "responses.jsonl").read_bytes()
    data.decode("utf-8")
    assert CANARY.encode() not in data
    assert sorted(r.trial for r in read_trials(out)) == [0, 1, 2]
