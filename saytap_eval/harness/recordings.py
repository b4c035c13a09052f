"""Genuine recorded answers: written by ``run --record``, served by the replay provider.

A recording set is a folder ``<model>/`` holding ``manifest.json`` (the
provenance: model, GGUF sha256 or API model id, endpoint kind, temperature, date) and
``answers.jsonl`` (one line per answer, keyed by request hash + trial index). Errors and empty
answers are never written. Nothing in here is written by hand.

Sets are found in two places: shipped with the toolkit (read through :mod:`saytap_eval.paths`)
and the user's own under ``./results/recordings`` (where ``run --record`` writes). The default
replay set is the shipped :data:`DEFAULT_SET`, by name, so recording a new set never changes what
``--model replay`` means; ``--model replay/<set>`` picks another.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from saytap_eval.errors import UsageError, printable
from saytap_eval.harness.base import ChatRequest, Completion, FatalProviderError, Provider
from saytap_eval.language.prompts import version
from saytap_eval.paths import recordings_dir, shipped_recordings_dir
from saytap_eval.runs.jsonio import iter_lines, parse, read_bytes, read_json
from saytap_eval.runs.records import clean

MANIFEST_NOTE = "Genuine model outputs captured by saytap-eval run --record. Do not edit by hand."
_BOOKKEEPING = ("created", "note", "additions")


def _merge_manifest(old: dict, provenance: dict, now: str) -> tuple[dict, int]:
    """Add a later recording session's provenance to a set's manifest without losing the first one.

    The top level stays the provenance of the set's first answers. A session whose provenance
    differs (another server build, say) is appended to ``additions`` once, and its answer lines
    carry ``provenance: i`` (the i-th addition, from 1); lines without the field are the top level's.

    Returns:
        The manifest to write and the index the new answer lines get (0: the top level).
    """
    if {k: v for k, v in old.items() if k not in _BOOKKEEPING} == provenance:
        return old, 0
    additions = list(old.get("additions", []))
    for i, add in enumerate(additions, start=1):
        if {k: v for k, v in add.items() if k != "created"} == provenance:
            return old, i
    additions.append(dict(provenance, created=now))
    return dict(old, additions=additions), len(additions)


def check_set_name(name: str) -> str:
    """``name`` if it can be a recording set's folder name: one plain path component.

    The name comes from the model (``--model openai/..``); ``..``, ``.``, a separator or a NUL would
    put the set outside the recordings folder (or nowhere).

    Raises:
        UsageError: the name is not a plain folder name (exit 2, before any request).
    """
    bad = (not name or name in (".", "..") or any(c in name for c in "/\\\0") or len(name) > 200
           or name != name.strip() or any(ord(c) < 32 for c in name))
    if bad:
        raise UsageError(f"--record: the model name {printable(repr(name))} cannot name a recording folder "
                         "(no '..', '.', separators or control characters); give another --model")
    return name


class RecordingWriter:
    """Appends answers to a recording set, one flushed line each."""

    def __init__(self, folder: Path, provenance: dict):
        self.folder = Path(folder)
        check_set_name(self.folder.name)
        if self.folder.resolve() == recordings_dir().resolve():  # a model named '.' collapses onto the root
            raise UsageError(f"--record: the model name would write into {recordings_dir()} itself, not a set "
                             "folder inside it; give another --model")
        self.folder.mkdir(parents=True, exist_ok=True)
        manifest = self.folder / "manifest.json"
        now = datetime.now(UTC).isoformat(timespec="seconds")
        meta = dict(provenance, created=now, note=MANIFEST_NOTE)
        self.provenance_index = 0
        if manifest.exists():
            old = read_json(manifest, "a recording manifest", FatalProviderError)
            meta, self.provenance_index = _merge_manifest(old, dict(provenance), now)
        manifest.write_text(json.dumps(clean(meta), indent=2) + "\n", encoding="utf-8")
        self._fh = open(self.folder / "answers.jsonl", "a", encoding="utf-8")
        self._lock = threading.Lock()

    def write(self, request: ChatRequest, completion: Completion, meta: dict) -> None:
        if not completion.text.strip():
            return
        if self.provenance_index:
            meta = dict(meta, provenance=self.provenance_index)
        line = dict(meta, key=request.key(), trial=request.trial, seed=request.seed, temperature=request.temperature,
                    max_tokens=request.max_tokens, text=completion.text, finish_reason=completion.finish_reason,
                    usage=completion.usage, model_id=completion.model_id,
                    recorded=datetime.now(UTC).isoformat(timespec="seconds"))
        with self._lock:  # clean(): valid UTF-8 whatever the provider sent (the sanitizer ran already)
            self._fh.write(json.dumps(clean(line), ensure_ascii=False) + "\n")
            self._fh.flush()

    def close(self) -> None:
        self._fh.close()


DEFAULT_SET = "qwen2.5-coder-1.5b-instruct-q4_k_m"
"""The shipped recording set ``--model replay`` uses. Chosen by name: a user's recordings never change it."""


@dataclass(frozen=True)
class RecordingSet:
    """One recording set on disk.

    Attributes:
        name: the folder name, used in ``--model replay/<name>``.
        folder: where it is.
        origin: ``shipped`` (inside the toolkit) or ``user`` (``./results/recordings``).
    """

    name: str
    folder: Path
    origin: str

    @property
    def default(self) -> bool:
        return self.origin == "shipped" and self.name == DEFAULT_SET


def _sets_in(root: Path, origin: str) -> list[RecordingSet]:
    if not root.is_dir():
        return []
    return [RecordingSet(p.name, p, origin) for p in sorted(root.iterdir()) if (p / "answers.jsonl").is_file()]


def recording_sets() -> list[RecordingSet]:
    """The shipped sets, then the user's (``./results/recordings``); in a checkout they are one folder."""
    shipped = _sets_in(shipped_recordings_dir(), "shipped")
    seen = {s.folder.resolve() for s in shipped}
    return shipped + [s for s in _sets_in(recordings_dir(), "user") if s.folder.resolve() not in seen]


def available() -> list[str]:
    """Names of every recording set, shipped first."""
    return [s.name for s in recording_sets()]


def find_set(name: str | None = None) -> RecordingSet:
    """The set ``name`` (the user's copy first when both have one), or the shipped default when None.

    Raises:
        FatalProviderError: no such set; the message lists the available ones.
    """
    sets = recording_sets()
    if name is None:
        found = [s for s in sets if s.default]
        if not found:
            raise FatalProviderError(f"the shipped recording set {DEFAULT_SET!r} is missing from "
                                     f"{shipped_recordings_dir()}; the installation is incomplete")
        return found[0]
    found = sorted((s for s in sets if s.name == name), key=lambda s: s.origin != "user")
    if not found:
        raise FatalProviderError(f"no recording set {name!r}; available: {', '.join(available()) or 'none'} "
                                 "(`saytap-eval recordings` lists them)")
    return found[0]


def read_answers(folder: Path) -> list[dict]:
    """The recorded answer lines of the set in ``folder``, parsed once (replay and listing share this).

    Raises:
        FatalProviderError: the file is unreadable, too large, not UTF-8, or a line is not a recorded
            answer (a string ``key`` and a string ``text``); the message names file and line.
    """
    path = Path(folder) / "answers.jsonl"
    recs = []
    for lineno, raw in iter_lines(read_bytes(path, "a recording's answers", FatalProviderError), path,
                                  FatalProviderError):
        where = f"{path}:{lineno}"
        try:
            rec = parse(raw, where, FatalProviderError)
        except FatalProviderError as exc:
            why = str(exc).split(": ", 1)[-1]  # the parser's reason, without the file:line it names again
            raise FatalProviderError(f"{where}: not a recorded answer line ({why}); recordings are written by "
                                     "run --record only") from None
        if not isinstance(rec, dict) or "key" not in rec or "text" not in rec:  # what replay needs
            raise FatalProviderError(f"{where}: not a recorded answer line; recordings "
                                     "are written by run --record only")
        if not isinstance(rec["text"], str) or not isinstance(rec["key"], str):
            found = type(rec["text"] if not isinstance(rec["text"], str) else rec["key"]).__name__
            raise FatalProviderError(f"{where}: the recorded text and key must be strings, found {found} "
                                     "(recordings are written by run --record only)")
        recs.append(rec)
    return recs


def read_manifest(folder: Path) -> dict:
    """A set's ``manifest.json`` (a JSON object), or FatalProviderError naming the file and line."""
    return read_json(Path(folder) / "manifest.json", "a recording manifest", FatalProviderError)


def listing() -> list[str]:
    """One line per recording set for ``saytap-eval recordings``; a broken set is listed with why, not fatal."""
    lines = []
    for s in recording_sets():
        tag = "shipped, default" if s.default else s.origin
        try:
            n = len(read_answers(s.folder))
            manifest = read_manifest(s.folder)
            what = f"{n:>5} answers  {manifest.get('provider', '?')}/{manifest.get('model', '?')}"
        except FatalProviderError as exc:
            what = f"unreadable: {exc}"
        lines.append(printable(f"replay/{s.name:<40} {what}  ({tag}: {s.folder})"))
    return lines


def recorded_interfaces(name: str | None = None) -> dict[bool, set[str]] | None:
    """The interfaces set ``name`` has answers for, free (False) and ``--structured`` (True);
    None when the set is missing or unreadable (the replay provider then says why)."""
    try:
        recs = read_answers(find_set(name).folder)
    except FatalProviderError:
        return None
    out: dict[bool, set[str]] = {False: set(), True: set()}
    for r in recs:
        if isinstance(r.get("interface"), str):  # a foreign line's list or object is no interface
            out[r.get("structured", False) is True].add(r["interface"])
    return out


class ReplayProvider(Provider):
    """Serves recorded answers by request key; never opens a network connection."""

    name = "replay"

    def __init__(self, name: str | None = None, folder: Path | None = None):
        self.folder = Path(folder) if folder is not None else find_set(name).folder
        self.manifest = read_manifest(self.folder)
        self.model = str(self.manifest.get("model", self.folder.name))
        self._answers: dict[str, dict] = {}
        self._by_trial: dict[tuple, dict] = {}  # (interface, command, trial, structured) -> record, to explain a miss
        for rec in read_answers(self.folder):
            self._answers[rec["key"]] = rec
            self._by_trial[(rec.get("interface"), rec.get("command"), rec.get("trial"),
                            bool(rec.get("structured", False)))] = rec

    def __len__(self) -> int:
        return len(self._answers)

    def complete(self, request: ChatRequest) -> Completion:
        rec = self._answers.get(request.key())
        if rec is None:
            meta = request.metadata or {}
            old = self._by_trial.get((meta.get("interface"), meta.get("command"), meta.get("trial"),
                                      request.response_format is not None))
            raise FatalProviderError(replay_miss_message(request, old, self.folder))
        return Completion(text=rec["text"], finish_reason=rec.get("finish_reason"), usage=rec.get("usage") or {},
                          model_id=rec.get("model_id"), replayed=True)

    def describe(self) -> dict:
        return {"provider": self.name, "recording": self.folder.name, "model": self.model,
                "recorded_with": {k: v for k, v in self.manifest.items() if k != "note"}}


# --- what a replay miss says ---------------------------------------------------------------------

REPLAY_FIX = ("If the change is intended: re-record with `saytap-eval run --record --model local/<name> --gguf FILE "
              "--interface all --commands all [--structured]`, or re-baseline with `saytap-eval run --interface all "
              "--no-sim --write-baseline tests/baselines/replay_summary.json` (and with `--structured --write-baseline "
              "tests/baselines/replay_summary_structured.json`).")


def replay_miss_message(request: Any, recorded: dict | None, folder: Path) -> str:
    """Why a request has no recorded answer: which trial, and what differs from the recording."""

    meta = request.metadata or {}
    which = (f"{meta.get('interface')} command {meta.get('command')} trial {meta.get('trial')}"
             if meta.get("interface") else f"trial {request.trial}")
    what = []
    if recorded is None:
        form = "--structured " if request.response_format is not None else "free-text "
        what.append(f"the recording has no {form}answer for this trial at all")
    else:
        if recorded.get("prompt_version") and recorded["prompt_version"] != version(request.prompt):
            what.append(f"the {meta.get('interface')} prompt changed (recorded with prompt version "
                        f"{recorded['prompt_version']}, this run's is {version(request.prompt)})")
        for k in ("temperature", "max_tokens"):
            if k in recorded and recorded[k] != getattr(request, k):
                what.append(f"{k} is {getattr(request, k)} (recorded at {recorded[k]})")
        if not what:
            what.append("the request differs from the recorded one (e.g. --structured)")
    return (f"no recorded answer for key {request.key()} ({which}) in {folder}: {'; '.join(what)}. " + REPLAY_FIX)
