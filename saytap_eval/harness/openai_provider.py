"""OpenAI-compatible chat completions over httpx, with bounded, honest retries.

Retried: 408, 429, 5xx, connection errors and timeouts, with exponential backoff and jitter,
honouring ``Retry-After``, bounded by ``max_attempts`` and ``max_total_s``. 400/404 fail the trial
at once. 401/403 and quota errors stop the run. The API key never appears in messages.
"""

from __future__ import annotations

import os
import random
import time
from dataclasses import dataclass

import httpx

from .providers import ChatRequest, Completion, FatalProviderError, Provider, ProviderError

RETRYABLE = {408, 409, 425, 429, 500, 502, 503, 504}


@dataclass(frozen=True)
class RetryPolicy:
    max_attempts: int = 6
    base_delay_s: float = 1.0
    max_delay_s: float = 30.0
    max_total_s: float = 180.0


def _retry_after(resp: httpx.Response) -> float | None:
    value = resp.headers.get("retry-after")
    try:
        return max(0.0, float(value)) if value is not None else None
    except ValueError:
        return None


def _is_quota(resp: httpx.Response) -> bool:
    try:
        err = resp.json().get("error", {})
    except Exception:
        return False
    code = str(err.get("code", "")) + str(err.get("type", ""))
    return "insufficient_quota" in code or "billing" in code


class OpenAIProvider(Provider):
    """Chat completions against ``base_url`` (default OpenAI's public API).

    Args:
        model: model name sent in the request (``gpt-4o``, or a local server's name).
        base_url: the server's ``/v1`` root.
        api_key_env: the environment variable holding the key (may be unset for local servers).
        transport: an httpx transport, for tests.
    """

    name = "openai"
    # how a JSON-schema response_format goes on the wire: "openai", or "json_object" for llama-cpp-python
    response_format_style = "openai"

    def __init__(self, model: str, base_url: str = "https://api.openai.com/v1", api_key_env: str = "OPENAI_API_KEY",
                 timeout_s: float = 120.0, retry: RetryPolicy = RetryPolicy(), transport: httpx.BaseTransport | None = None,
                 sleep=time.sleep):
        self.model = model
        self.base_url = base_url.rstrip("/")
        self.api_key_env = api_key_env
        self.retry = retry
        self._sleep = sleep
        key = os.environ.get(api_key_env)
        headers = {"Authorization": f"Bearer {key}"} if key else {}
        self._client = httpx.Client(base_url=self.base_url, headers=headers, timeout=timeout_s, transport=transport)

    def describe(self) -> dict:
        return {"provider": self.name, "base_url": self.base_url, "model": self.model, "api_key_env": self.api_key_env}

    def _where(self) -> str:
        return f"model {self.model!r} at {self.base_url}"

    def complete(self, request: ChatRequest) -> Completion:
        body = dict(request.canonical(), model=self.model, seed=request.seed, n=1)
        if body.get("response_format") is not None:  # the JSON schema in the form this server takes
            from ..structured import wire_format

            body["response_format"] = wire_format(dict(body["response_format"]), self.response_format_style)
        start = time.monotonic()
        attempt = 0
        while True:
            attempt += 1
            delay: float | None = None
            try:
                resp = self._client.post("/chat/completions", json=body)
            except httpx.TimeoutException:
                problem = "timed out"
            except httpx.TransportError as exc:
                problem = f"connection error ({type(exc).__name__})"
            else:
                if resp.status_code == 200:
                    return self._parse(resp, attempt - 1, time.monotonic() - start)
                if resp.status_code in (401, 403):
                    raise FatalProviderError(f"{self._where()} refused the credentials (HTTP {resp.status_code}); "
                                             f"check the key in ${self.api_key_env}")
                if resp.status_code == 429 and _is_quota(resp):
                    raise FatalProviderError(f"{self._where()} reports the quota is exhausted (HTTP 429)")
                if resp.status_code not in RETRYABLE:
                    raise ProviderError(f"{self._where()} answered HTTP {resp.status_code}: {resp.text[:200]}")
                problem = f"HTTP {resp.status_code}"
                delay = _retry_after(resp)
            elapsed = time.monotonic() - start
            if delay is None:
                delay = min(self.retry.max_delay_s, self.retry.base_delay_s * 2 ** (attempt - 1))
                delay *= random.uniform(0.5, 1.0)
            if attempt >= self.retry.max_attempts or elapsed + delay > self.retry.max_total_s:
                raise ProviderError(f"{self._where()}: {problem} after {attempt} attempts")
            self._sleep(delay)

    def _parse(self, resp: httpx.Response, retries: int, latency: float) -> Completion:
        try:
            data = resp.json()
            choice = data["choices"][0]
            text = choice["message"].get("content") or ""
        except (ValueError, KeyError, IndexError, TypeError, AttributeError):
            raise ProviderError(f"{self._where()} returned a body that is not a chat completion: {resp.text[:120]!r}")
        return Completion(text=text, finish_reason=choice.get("finish_reason"), usage=data.get("usage") or {},
                          latency_s=latency, retries=retries, model_id=data.get("model"))

    def close(self) -> None:
        self._client.close()
