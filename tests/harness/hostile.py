"""A hostile OpenAI-compatible server on 127.0.0.1: it answers in raw bytes, as slowly as it likes.

:class:`fakes.ScriptedServer` answers whole; this one writes its own status line, headers and body
so it can trickle them (one chunk every ``gap_s``), which is what a per-read timeout cannot stop.
Its answers are HAND-WRITTEN, not model output.
"""

from __future__ import annotations

import json
import socket
import threading
import time


class TrickleServer:
    """Serves ``body`` (bytes) after a 200 header, ``chunk`` bytes every ``gap_s`` seconds.

    Args:
        body: the response body.
        gap_s: the pause before each chunk.
        chunk: bytes per write.
        trickle_headers: trickle the status line and headers too, not only the body.
    """

    def __init__(self, body: bytes, gap_s: float = 0.05, chunk: int = 1, trickle_headers: bool = False):
        self.body, self.gap_s, self.chunk, self.trickle_headers = body, gap_s, chunk, trickle_headers
        self.requests = 0
        self._sock = socket.socket()
        self._sock.bind(("127.0.0.1", 0))
        self._sock.listen(8)
        self._stop = threading.Event()
        self.url = f"http://127.0.0.1:{self._sock.getsockname()[1]}/v1"
        self._thread = threading.Thread(target=self._serve, daemon=True)

    def _serve(self) -> None:
        self._sock.settimeout(0.1)
        while not self._stop.is_set():
            try:
                conn, _ = self._sock.accept()
            except OSError:
                continue
            threading.Thread(target=self._answer, args=(conn,), daemon=True).start()

    def _answer(self, conn: socket.socket) -> None:
        try:
            data = b""
            while b"\r\n\r\n" not in data:
                data += conn.recv(65536)
            head, _, rest = data.partition(b"\r\n\r\n")
            length = next((int(ln.split(b":")[1]) for ln in head.split(b"\r\n") if ln.lower().startswith(b"content-length")), 0)
            while len(rest) < length:
                rest += conn.recv(65536)
            self.requests += 1
            header = (f"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {len(self.body)}\r\n\r\n"
                      ).encode()
            if not self.trickle_headers:
                conn.sendall(header)
                header = b""
            blob = header + self.body
            for i in range(0, len(blob), self.chunk):
                if self._stop.is_set():
                    return
                time.sleep(self.gap_s)
                conn.sendall(blob[i:i + self.chunk])
        except OSError:  # the client gave up: that is the point
            pass
        finally:
            conn.close()

    def __enter__(self) -> TrickleServer:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._sock.close()


def chat_bytes(text: str, **fields) -> bytes:
    """A chat completion body as bytes (``fields`` replace or add top-level fields)."""
    body = {"model": "fake", "choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
            "usage": {"prompt_tokens": 5, "completion_tokens": 5}}
    body.update(fields)
    return json.dumps(body).encode()
