"""Genuine recorded answers: written by ``run --record``, served by the replay provider.

A recording set is a folder ``results/recordings/<model>/`` holding ``manifest.json`` (the
provenance: model, GGUF sha256 or API model id, endpoint kind, temperature, date) and
``answers.jsonl`` (one line per answer, keyed by request hash + trial index). Errors and empty
answers are never written. Nothing in here is written by hand.
"""

from __future__ import annotations

import json
import threading
from datetime import datetime, timezone
from pathlib import Path

from ..paths import recordings_dir
from .providers import ChatRequest, Completion, FatalProviderError, Provider


class RecordingWriter:
    """Appends answers to a recording set, one flushed line each."""

    def __init__(self, folder: Path, provenance: dict):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        manifest = self.folder / "manifest.json"
        meta = dict(provenance, created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    note="Genuine model outputs captured by saytap-eval run --record. Do not edit by hand.")
        if manifest.exists():
            old = json.loads(manifest.read_text())
            meta["created"] = old.get("created", meta["created"])
        manifest.write_text(json.dumps(meta, indent=2) + "\n")
        self._fh = open(self.folder / "answers.jsonl", "a", encoding="utf-8")
        self._lock = threading.Lock()

    def write(self, request: ChatRequest, completion: Completion, meta: dict) -> None:
        if not completion.text.strip():
            return
        line = dict(meta, key=request.key(), trial=request.trial, seed=request.seed, temperature=request.temperature,
                    max_tokens=request.max_tokens, text=completion.text, finish_reason=completion.finish_reason,
                    usage=completion.usage, model_id=completion.model_id,
                    recorded=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        with self._lock:
            self._fh.write(json.dumps(line, ensure_ascii=False) + "\n")
            self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def available() -> list[str]:
    root = recordings_dir()
    return sorted(p.name for p in root.iterdir() if (p / "answers.jsonl").exists()) if root.exists() else []


class ReplayProvider(Provider):
    """Serves recorded answers by request key; never opens a network connection."""

    name = "replay"

    def __init__(self, name: str | None = None, folder: Path | None = None):
        if folder is None:
            names = available()
            if not names:
                raise FatalProviderError(f"no recordings under {recordings_dir()}; record some with "
                                         "`saytap-eval run --record --model ...`")
            if name is None:
                name = names[0]
            if name not in names:
                raise FatalProviderError(f"no recording set {name!r}; available: {', '.join(names)}")
            folder = recordings_dir() / name
        self.folder = Path(folder)
        self.manifest = json.loads((self.folder / "manifest.json").read_text())
        self.model = self.manifest.get("model", self.folder.name)
        self._answers: dict[str, dict] = {}
        with open(self.folder / "answers.jsonl", encoding="utf-8") as fh:
            for raw in fh:
                if raw.strip():
                    rec = json.loads(raw)
                    self._answers[rec["key"]] = rec

    def __len__(self) -> int:
        return len(self._answers)

    def complete(self, request: ChatRequest) -> Completion:
        rec = self._answers.get(request.key())
        if rec is None:
            raise FatalProviderError(
                f"no recorded answer for key {request.key()} in {self.folder} (the prompt, temperature, max_tokens "
                f"or trial differ from the recording); record it with `saytap-eval run --record --model <model> ...`")
        return Completion(text=rec["text"], finish_reason=rec.get("finish_reason"), usage=rec.get("usage") or {},
                          model_id=rec.get("model_id"), replayed=True)

    def describe(self) -> dict:
        return {"provider": self.name, "recording": self.folder.name, "model": self.model,
                "recorded_with": {k: v for k, v in self.manifest.items() if k != "note"}}
