"""The embedded offline model: llama.cpp's OpenAI-compatible server for one GGUF file.

Starts ``python -m llama_cpp.server`` (extra ``local``: ``llama-cpp-python[server]``), or with
``server=PATH`` llama.cpp's own ``llama-server`` binary, on 127.0.0.1, waits for ``/v1/models``,
speaks to it through OpenAIProvider, and stops it by process id on close, also on error or Ctrl-C.
Facts measured on the project's 2-core machines: build llama-cpp-python with
``CMAKE_ARGS="-DGGML_NATIVE=OFF"`` (the native build's AMX kernels fault on the first request), use
2 threads and ``OMP_WAIT_POLICY=passive``. llama-cpp-python masks the whole 152k-token vocabulary
with a JSON-schema grammar before sampling each token, so ``--structured`` answers took 20 s there
instead of 7 s; ``llama-server`` checks the sampled token first and masks only when it is rejected.

The binary gets llama-cpp-python's server defaults (:data:`PY_SERVER_SAMPLING`) with every
request, so both servers sample with the same settings (llama-server's own ``repeat_penalty`` is
1.0, llama-cpp-python's 1.1).
"""

from __future__ import annotations

import hashlib
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

from saytap_eval.harness.base import ChatRequest, Completion, FatalProviderError, Provider
from saytap_eval.harness.openai_provider import OpenAIProvider


def sha256_file(path: Path, chunk: int = 1 << 22) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


PY_SERVER_SAMPLING = {"top_k": 40, "top_p": 0.95, "min_p": 0.05, "repeat_penalty": 1.1, "repeat_last_n": 64}
"""llama-cpp-python 0.3's chat-completion defaults (``llama_cpp/server/types.py``, penalty window 64)."""


def server_command(server: str | None, gguf: Path, port: int, threads: int, n_ctx: int, alias: str) -> list[str]:
    """The command line of the server process: llama-cpp-python's module, or the ``llama-server`` at ``server``."""
    if server is None:
        return [sys.executable, "-m", "llama_cpp.server", "--model", str(gguf), "--host", "127.0.0.1",
                "--port", str(port), "--n_threads", str(threads), "--n_ctx", str(n_ctx), "--model_alias", alias]
    return [server, "--model", str(gguf), "--host", "127.0.0.1", "--port", str(port), "--threads", str(threads),
            "--ctx-size", str(n_ctx), "--alias", alias, "--parallel", "1"]


def server_version(server: str) -> str:
    """``llama-server --version``'s first line (it names the build number and commit)."""
    try:
        out = subprocess.run([server, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise FatalProviderError(f"--llama-server {server}: cannot run it ({exc})") from None
    lines = [ln.strip() for ln in (out.stdout + out.stderr).splitlines() if ln.strip().startswith("version")]
    return lines[0] if lines else "unknown version"


class LocalProvider(Provider):
    """A GGUF model served by llama.cpp on 127.0.0.1 for the lifetime of this object.

    Args:
        gguf: the model file.
        server: None for ``python -m llama_cpp.server``, or the path of a ``llama-server`` binary.
    """

    name = "local"

    def __init__(self, gguf: str | Path, threads: int = 2, n_ctx: int = 4096, startup_timeout_s: float = 300.0,
                 log_path: Path | None = None, server: str | None = None):
        self.gguf = Path(gguf)
        if not self.gguf.is_file():
            raise FatalProviderError(f"GGUF file not found: {self.gguf}")
        self.server = server
        if server is None:
            try:
                import llama_cpp  # noqa: F401
            except ImportError:
                raise FatalProviderError("the local provider needs llama-cpp-python: "
                                         "CMAKE_ARGS='-DGGML_NATIVE=OFF' pip install 'saytap-eval[local]'") from None
            self.server_version = None
        else:
            if not (Path(server).is_file() and os.access(server, os.X_OK)):
                raise FatalProviderError(f"--llama-server {server}: not an executable file")
            self.server_version = server_version(server)
        self.model = self.gguf.stem
        self.sha256 = sha256_file(self.gguf)
        self.port = _free_port()
        env = dict(os.environ, OMP_WAIT_POLICY="passive")
        self._log = open(log_path or os.devnull, "ab")
        self._proc = subprocess.Popen(server_command(server, self.gguf, self.port, threads, n_ctx, self.model),
                                      stdout=self._log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        self._inner: OpenAIProvider | None = None
        try:
            self._wait_ready(startup_timeout_s)
        except BaseException:
            self.close()
            raise
        self._inner = OpenAIProvider(self.model, base_url=f"http://127.0.0.1:{self.port}/v1", api_key_env="SAYTAP_LOCAL_NO_KEY",
                                     extra_body=PY_SERVER_SAMPLING if server is not None else None)
        if server is None:
            # llama-cpp-python's server takes {"type": "json_object", "schema": ...}, not OpenAI's json_schema form
            self._inner.response_format_style = "json_object"

    def _wait_ready(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        url = f"http://127.0.0.1:{self.port}/v1/models"
        while time.monotonic() < deadline:
            if self._proc.poll() is not None:
                raise FatalProviderError(f"llama.cpp server exited with status {self._proc.returncode} while loading {self.gguf}")
            try:
                if httpx.get(url, timeout=2.0).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.5)
        raise FatalProviderError(f"llama.cpp server did not answer {url} within {timeout_s:.0f} s")

    def complete(self, request: ChatRequest) -> Completion:
        assert self._inner is not None
        c = self._inner.complete(request)
        return Completion(text=c.text, finish_reason=c.finish_reason, usage=c.usage, latency_s=c.latency_s,
                          retries=c.retries, model_id=c.model_id)

    def describe(self) -> dict:
        out = {"provider": self.name, "model": self.model, "gguf_file": self.gguf.name, "gguf_sha256": self.sha256,
               "endpoint": "llama_cpp.server (OpenAI-compatible chat completions)"}
        if self.server is not None:
            out.update(endpoint=f"llama.cpp llama-server, {self.server_version} (OpenAI-compatible chat completions)",
                       sampling=dict(PY_SERVER_SAMPLING))
        return out

    def close(self) -> None:
        if self._inner is not None:
            self._inner.close()
            self._inner = None
        proc = getattr(self, "_proc", None)
        if proc is not None and proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        if getattr(self, "_log", None) is not None:
            self._log.close()
            self._log = None
