"""The local provider's process handling, against a fake llama_cpp.server (tests/fake_llama)."""

import hashlib
import os
import sys
from pathlib import Path

import pytest

from saytap_eval.harness.local import LocalProvider
from saytap_eval.harness.providers import ChatRequest, FatalProviderError

FAKE = str(Path(__file__).parents[1] / "fake_llama")


@pytest.fixture
def fake_llama(monkeypatch):
    monkeypatch.syspath_prepend(FAKE)
    monkeypatch.setenv("PYTHONPATH", FAKE + os.pathsep + os.environ.get("PYTHONPATH", ""))
    sys.modules.pop("llama_cpp", None)
    yield
    sys.modules.pop("llama_cpp", None)


def test_starts_answers_with_distinct_seeds_and_stops(tmp_path, fake_llama):
    gguf = tmp_path / "tiny.gguf"
    gguf.write_bytes(b"GGUF fake weights")
    with LocalProvider(gguf, startup_timeout_s=30) as p:
        pid = p._proc.pid
        a = p.complete(ChatRequest("m", "Input: Stand still", 0.5, 32, seed=1, trial=0))
        b = p.complete(ChatRequest("m", "Input: Stand still", 0.5, 32, seed=2, trial=1))
        assert "seed 1" in a.text and "seed 2" in b.text
        desc = p.describe()
        assert desc["gguf_sha256"] == hashlib.sha256(gguf.read_bytes()).hexdigest() and desc["model"] == "tiny"
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_missing_file_and_dead_server_are_fatal(tmp_path, fake_llama):
    with pytest.raises(FatalProviderError, match="not found"):
        LocalProvider(tmp_path / "missing.gguf")
    broken = tmp_path / "fake2"
    (broken / "llama_cpp" / "server").mkdir(parents=True)
    (broken / "llama_cpp" / "__init__.py").write_text("")
    (broken / "llama_cpp" / "server" / "__init__.py").write_text("")
    (broken / "llama_cpp" / "server" / "__main__.py").write_text("raise SystemExit(7)")
    os.environ["PYTHONPATH"] = str(broken)
    gguf = tmp_path / "x.gguf"
    gguf.write_bytes(b"x")
    with pytest.raises(FatalProviderError, match="exited with status 7"):
        LocalProvider(gguf, startup_timeout_s=30)


def test_native_llama_server_gets_the_python_servers_sampling_and_openai_schema_form(tmp_path):
    """``--llama-server PATH``: the binary's flags, llama-cpp-python's defaults on the wire, its version in describe()."""
    import json

    from saytap_eval.harness.local import PY_SERVER_SAMPLING

    gguf = tmp_path / "tiny.gguf"
    gguf.write_bytes(b"GGUF fake weights")
    schema = {"type": "json_schema", "json_schema": {"name": "x", "schema": {"type": "object"}}}
    with LocalProvider(gguf, startup_timeout_s=30, server=str(Path(FAKE) / "llama-server")) as p:
        pid = p._proc.pid
        echo = json.loads(p.complete(ChatRequest("m", "Input: Trot", 0.5, 32, seed=5, trial=0, response_format=schema)).text)
        desc = p.describe()
    assert echo["seed"] == 5 and echo["repeat_penalty"] == PY_SERVER_SAMPLING["repeat_penalty"] == 1.1
    assert echo["response_format"]["type"] == "json_schema"  # llama-server takes OpenAI's form
    assert "llama-server, version: 9999 (fake)" in desc["endpoint"] and desc["sampling"] == PY_SERVER_SAMPLING
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_native_server_that_is_not_executable_is_fatal(tmp_path):
    gguf = tmp_path / "x.gguf"
    gguf.write_bytes(b"x")
    with pytest.raises(FatalProviderError, match="--llama-server .* not an executable file"):
        LocalProvider(gguf, server=str(tmp_path / "nope"))
