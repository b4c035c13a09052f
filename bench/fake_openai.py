"""A local OpenAI-compatible fake for benchmarks: fixed latency, a HAND-WRITTEN fixed answer."""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

ANSWER = ("Output: 0.5\nFL: 11111111111111111000000000\nFR: 00000000011111111111111111\n"
          "RL: 00000000011111111111111111\nRR: 11111111111111111000000000")


class FakeOpenAI:
    def __init__(self, latency_s: float = 0.0):
        latency = latency_s

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"
            wbufsize = 1 << 16  # one send per response: avoids Nagle + delayed-ACK stalls (40 ms)
            disable_nagle_algorithm = True

            def do_POST(self):  # noqa: N802
                self.rfile.read(int(self.headers["Content-Length"]))
                if latency:
                    time.sleep(latency)
                body = json.dumps({"model": "fake", "choices": [{"message": {"content": ANSWER}, "finish_reason": "stop"}],
                                   "usage": {}}).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *a):
                pass

        ThreadingHTTPServer.daemon_threads = True
        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.request_queue_size = 128
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()
