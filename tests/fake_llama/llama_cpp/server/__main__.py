"""Fake ``python -m llama_cpp.server``: same flags, an OpenAI-compatible subset, a HAND-WRITTEN answer."""

import argparse
import json
from http.server import BaseHTTPRequestHandler, HTTPServer

ap = argparse.ArgumentParser()
for flag in ("--model", "--host", "--port", "--n_threads", "--n_ctx", "--model_alias"):
    ap.add_argument(flag)
args = ap.parse_args()


class Handler(BaseHTTPRequestHandler):
    def _send(self, body):
        data = json.dumps(body).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def do_GET(self):  # noqa: N802
        self._send({"data": [{"id": args.model_alias}]})

    def do_POST(self):  # noqa: N802
        req = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        self._send({"model": args.model_alias, "usage": {"completion_tokens": 3},
                    "choices": [{"message": {"content": f"Output: 0.0\nGait: STAND_STILL\n(seed {req['seed']})"},
                                 "finish_reason": "stop"}]})

    def log_message(self, *a):
        pass


HTTPServer((args.host, int(args.port)), Handler).serve_forever()
