"""OpenAI-compatible chat completions over httpx, with bounded, honest retries.

Retried: 408, 409, 425, 429, 5xx, connection errors and timeouts, with exponential backoff and
jitter, honouring ``Retry-After``, bounded by ``max_attempts`` and by ``max_total_s`` for the whole
trial. ``timeout_s`` is a deadline for the whole attempt (connect, headers and body), not for each
read: every socket operation gets only what is left of it (:class:`AttemptDeadline`), so a server
that trickles its answer a byte at a time is cut off at the timeout, and an attempt's deadline is
cut to what is left of the trial's budget. A body is read up to MAX_BODY_BYTES. ``Retry-After: 0``
still waits ``min_delay_s``: a server that asks for no pause must not get a tight loop.
400/404 (and any other 4xx) fail the trial at once: retrying cannot fix them. 401/403, quota
errors and an invalid URL stop the run. The API key never appears in messages: every field of a
response and every error body goes through :mod:`saytap_eval.harness.redact` before it is kept.
"""

from __future__ import annotations

import os
import random
import time
from dataclasses import dataclass

import httpx

from saytap_eval.harness.base import ChatRequest, Completion, FatalProviderError, Provider, ProviderError
from saytap_eval.harness.redact import redact, sanitize, sanitize_answer
from saytap_eval.language.structured import wire_format

RETRYABLE = {408, 409, 425, 429, 500, 502, 503, 504}
DEFAULT_TIMEOUT_S = 60.0
BODY_SNIPPET = 200
# An answer of max_tokens 32768 is well under 1 MiB of JSON; a body past this is a broken server.
MAX_BODY_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True)
class RetryPolicy:
    """How hard one trial tries: at most ``max_attempts`` requests and ``max_total_s`` seconds in all."""

    max_attempts: int = 6
    base_delay_s: float = 1.0
    max_delay_s: float = 30.0
    max_total_s: float = 180.0
    min_delay_s: float = 0.25  # the least pause between attempts, whatever Retry-After says


class AttemptDeadline(dict):
    """httpx's per-request timeout mapping whose every value is the time left until one deadline.

    httpcore looks the timeout up for each connect, write and read (``timeouts.get("read")``), so
    answering with what is left makes the whole attempt, not each read, end at the deadline.
    """

    def __init__(self, deadline: float):
        super().__init__(connect=None, read=None, write=None, pool=None)
        self.deadline = deadline

    def left(self) -> float:
        return max(0.001, self.deadline - time.monotonic())

    def get(self, key, default=None):
        return self.left()

    def __getitem__(self, key):
        return self.left()


class BodyTooLarge(Exception):
    """The server's body passed MAX_BODY_BYTES."""


def _retry_after(resp: httpx.Response) -> float | None:
    value = resp.headers.get("retry-after")
    try:
        return max(0.0, float(value)) if value is not None else None
    except ValueError:
        return None


def _is_quota(resp: httpx.Response) -> bool:
    try:
        err = resp.json().get("error", {})
    except Exception:  # not JSON, not an object, nested too deep: not a quota answer
        return False
    if not isinstance(err, dict):
        return False
    code = str(err.get("code", "")) + str(err.get("type", ""))
    return "insufficient_quota" in code or "billing" in code


def content_text(content) -> tuple[str, str | None]:
    """The answer text of a message's ``content``, and a reason when it holds no text.

    Servers send a string, null, or (newer APIs) a list of parts ``{"type": "text", "text": ...}``;
    the text parts are joined. Anything else is not an answer: ``("", reason)``.
    """
    if content is None:
        return "", None
    if isinstance(content, str):
        return content, None
    if isinstance(content, list):
        texts = []
        for part in content:
            if isinstance(part, str):
                texts.append(part)
            elif isinstance(part, dict) and isinstance(part.get("text"), str):
                texts.append(part["text"])
        if texts or not content:
            return "".join(texts), None
        return "", "the server's message content is a list with no text parts"
    return "", f"the server's message content is a {type(content).__name__}, not text"


class OpenAIProvider(Provider):
    """Chat completions against ``base_url`` (default OpenAI's public API).

    Args:
        model: model name sent in the request (``gpt-4o``, or a local server's name).
        base_url: the server's ``/v1`` root.
        api_key_env: the environment variable holding the key; None sends no key.
        timeout_s: the longest one HTTP attempt may take (cut to what is left of the trial's budget).
        retry: attempts and the per-trial time budget.
        transport: an httpx transport, for tests.
        extra_body: server-specific sampling fields sent with every request (llama.cpp's ``top_k``,
            ``repeat_penalty``...); they never replace the request's own fields and are not part of
            the recording key, so a provider that sets them says so in :meth:`describe`.
    """

    name = "openai"
    # how a JSON-schema response_format goes on the wire: "openai", or "json_object" for llama-cpp-python
    response_format_style = "openai"

    def __init__(self, model: str, base_url: str = "https://api.openai.com/v1", api_key_env: str | None = "OPENAI_API_KEY",
                 timeout_s: float = DEFAULT_TIMEOUT_S, retry: RetryPolicy = RetryPolicy(),
                 transport: httpx.BaseTransport | None = None, sleep=time.sleep, extra_body: dict | None = None):
        self.model = model
        self.extra_body = dict(extra_body or {})
        self.base_url = base_url.rstrip("/")
        self.api_key_env = api_key_env
        self.timeout_s = timeout_s
        self.retry = retry
        self._sleep = sleep
        key = os.environ.get(api_key_env) if api_key_env else None
        self._secrets = [key] if key else []
        headers = {"Authorization": f"Bearer {key}"} if key else {}
        try:
            self._client = httpx.Client(base_url=self.base_url, headers=headers, timeout=timeout_s, transport=transport)
        except (httpx.InvalidURL, ValueError, TypeError) as exc:
            raise FatalProviderError(f"--base-url {base_url!r} is not a valid URL ({exc})") from None

    def describe(self) -> dict:
        out = {"provider": self.name, "base_url": self.base_url, "model": self.model, "api_key_env": self.api_key_env}
        if self.extra_body:
            out["extra_body"] = dict(self.extra_body)
        return out

    def _where(self) -> str:
        return f"model {self.model!r} at {self.base_url}"

    def _body(self, resp: httpx.Response) -> str:
        return sanitize(redact(resp.text[:BODY_SNIPPET * 4], self._secrets), self._secrets)[:BODY_SNIPPET]

    def _attempt(self, body: dict, seconds: float) -> httpx.Response:
        """One POST read whole (status, headers and at most MAX_BODY_BYTES of body) within ``seconds``.

        Raises:
            httpx.TimeoutException: the deadline passed, in any phase.
            BodyTooLarge: the body is larger than MAX_BODY_BYTES.
        """
        deadline = AttemptDeadline(time.monotonic() + seconds)
        request = self._client.build_request("POST", "/chat/completions", json=body,
                                             extensions={"timeout": deadline})
        resp = self._client.send(request, stream=True)
        try:
            chunks, size = [], 0
            for chunk in resp.iter_bytes():  # decoded: the cap holds for what a gzip body unpacks to
                size += len(chunk)
                if size > MAX_BODY_BYTES:
                    raise BodyTooLarge()
                chunks.append(chunk)
                if time.monotonic() > deadline.deadline:  # a transport that ignores the timeout mapping
                    raise httpx.ReadTimeout("the attempt's deadline passed", request=request)
            data = b"".join(chunks)
        finally:
            resp.close()
        # a whole response again, so the callers see an ordinary one (already decoded: no content-encoding)
        headers = [(k, v) for k, v in resp.headers.multi_items() if k.lower() != "content-encoding"]
        return httpx.Response(resp.status_code, headers=headers, content=data, request=request)

    def complete(self, request: ChatRequest) -> Completion:
        body = dict(self.extra_body)
        body.update(request.canonical(), model=self.model, seed=request.seed, n=1)
        if body.get("response_format") is not None:  # the JSON schema in the form this server takes

            body["response_format"] = wire_format(dict(body["response_format"]), self.response_format_style)
        start = time.monotonic()
        attempt = 0
        while True:
            attempt += 1
            delay: float | None = None
            left = self.retry.max_total_s - (time.monotonic() - start)
            try:
                resp = self._attempt(body, max(0.01, min(self.timeout_s, left)))
            except httpx.TimeoutException:
                problem = "timed out"
            except BodyTooLarge:
                raise ProviderError(f"{self._where()} sent a body larger than {MAX_BODY_BYTES} bytes") from None
            except (httpx.UnsupportedProtocol, httpx.InvalidURL) as exc:
                raise FatalProviderError(f"{self._where()}: the URL cannot be used ({exc})") from None
            except httpx.TransportError as exc:
                problem = f"connection error ({type(exc).__name__})"
            else:
                if resp.status_code == 200:
                    return self._parse(resp, attempt - 1, time.monotonic() - start)
                if resp.status_code in (401, 403):
                    raise FatalProviderError(f"{self._where()} refused the credentials (HTTP {resp.status_code}); "
                                             f"check the key in ${self.api_key_env}" if self.api_key_env else
                                             f"{self._where()} refused the request (HTTP {resp.status_code}) and no key "
                                             "was sent; name the variable holding it with --api-key-env")
                if resp.status_code == 429 and _is_quota(resp):
                    raise FatalProviderError(f"{self._where()} reports the quota is exhausted (HTTP 429)")
                if resp.status_code not in RETRYABLE:
                    raise ProviderError(f"{self._where()} answered HTTP {resp.status_code}: {self._body(resp)}")
                problem = f"HTTP {resp.status_code}"
                delay = _retry_after(resp)
            elapsed = time.monotonic() - start
            if delay is None:
                delay = min(self.retry.max_delay_s, self.retry.base_delay_s * 2 ** (attempt - 1))
                delay *= random.uniform(0.5, 1.0)
            delay = max(delay, self.retry.min_delay_s)
            if attempt >= self.retry.max_attempts or elapsed + delay >= self.retry.max_total_s:
                raise ProviderError(f"{self._where()}: {problem} after {attempt} attempts ({elapsed:.0f} s)")
            self._sleep(delay)

    def _parse(self, resp: httpx.Response, retries: int, latency: float) -> Completion:
        try:
            data = resp.json()
            choice = data["choices"][0]
            message = choice["message"]
            raw = message.get("content")
            finish = choice.get("finish_reason")
            usage = data.get("usage")
        except (ValueError, KeyError, IndexError, TypeError, AttributeError, RecursionError):
            raise ProviderError(f"{self._where()} returned a body that is not a chat completion: "
                                f"{self._body(resp)[:120]!r}") from None
        text, problem = content_text(raw)
        model = data.get("model")
        return Completion(text=sanitize_answer(text, self._secrets),
                          finish_reason=sanitize(finish, self._secrets) if isinstance(finish, str) else None,
                          usage=sanitize(usage, self._secrets) if isinstance(usage, dict) else {}, latency_s=latency,
                          retries=retries, model_id=sanitize(model, self._secrets) if isinstance(model, str) else None,
                          content_error=problem)

    def close(self) -> None:
        self._client.close()
