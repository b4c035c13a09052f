"""Test doubles behind the toolkit's real interfaces. Their answers are HAND-WRITTEN, not model output."""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from handwritten.answers import CORRECT_OURS, PACE, ours
from saytap_eval.harness.providers import ChatRequest, Completion, Provider


class FakeProvider(Provider):
    """Answers deterministically from the request's seed: usually right, sometimes a pace, sometimes junk."""

    name = "fake"

    def __init__(self, fail_after: int | None = None):
        self.calls: list[ChatRequest] = []
        self.fail_after = fail_after

    def complete(self, request: ChatRequest) -> Completion:
        if self.fail_after is not None and len(self.calls) >= self.fail_after:
            raise KeyboardInterrupt("simulated kill")
        self.calls.append(request)
        # What is being asked comes from the request's metadata (as the harness sends it), not the prompt.
        iface, cid = request.metadata["interface"], request.metadata["command"]
        pick = request.seed % 3
        if iface == "gait":
            text = "Output: 0.5\nGait: TROT" if pick else "Output: 0.0\nGait: STAND_STILL"
        elif iface == "sinusoid":
            text = "Output: 0.5\nFL: 0.13 10 -0.36\nFR: 0.13 8.7 -0.36\nRL: 0.13 8.7 -0.36\nRR: 0.13 10 -0.36"
        else:
            text = CORRECT_OURS[cid] if pick == 0 else ours(0.5, PACE) if pick == 1 else "I cannot do that."
        return Completion(text=text, finish_reason="stop", usage={"completion_tokens": 10})


class ScriptedServer:
    """A tiny OpenAI-compatible HTTP server on 127.0.0.1 that plays a script of responses.

    Each script item is (status, headers, body-dict-or-str, or a callable (request body, request
    headers) -> body, e.g. to echo the headers back). The last item repeats. ``delay_s`` stalls
    every answer (a slow or hung server).
    """

    def __init__(self, script, delay_s: float = 0.0):
        self.script = list(script)
        self.delay_s = delay_s
        self.requests: list[dict] = []
        self.headers: list[dict] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append(body)
                outer.headers.append(dict(self.headers))
                status, headers, payload = outer.script[min(len(outer.requests) - 1, len(outer.script) - 1)]
                if outer.delay_s:
                    time.sleep(outer.delay_s)
                if callable(payload):
                    payload = payload(body, dict(self.headers))
                data = payload if isinstance(payload, str) else json.dumps(payload)
                self.send_response(status)
                for k, v in headers.items():
                    self.send_header(k, v)
                self.send_header("Content-Type", "application/json")
                self.end_headers()
                self.wfile.write(data.encode())

            def log_message(self, *a):
                pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.handle_error = lambda *a: None  # a client that gave up (timeout, Ctrl-C) is not an error here
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()


def chat_body(text: str, finish: str = "stop") -> dict:
    return {"model": "fake", "choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": finish}],
            "usage": {"prompt_tokens": 5, "completion_tokens": 5}}
