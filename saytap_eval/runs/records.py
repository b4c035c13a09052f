"""The typed record of one trial (``responses.jsonl``, schema version ``SCHEMA_VERSION``) and its caps.

:mod:`saytap_eval.runs.folder` writes and reads these records; nothing else serializes them.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Iterable

from saytap_eval.errors import UsageError, storable
from saytap_eval.language.judge import trial_key

SCHEMA_VERSION = 1
TOOL = "saytap-eval"


class RunFolderError(UsageError, ValueError):
    """A run folder (or a path given as one) that cannot be used; the message names file and line."""

# A 4 x 26 pattern with prose is under 2 KiB; 64 KiB keeps any honest answer whole and stops a
# runaway server from filling the disk and the report.
RAW_TEXT_CAP = 64 * 1024
REASON_CAP = 400


def cap_text(text: str | None, limit: int) -> tuple[str | None, bool]:
    """``text`` cut to ``limit`` characters, and whether it was cut."""
    if text is None or len(text) <= limit:
        return text, False
    return text[:limit], True


def cap_reason(reason: str | None) -> str | None:
    """A reason short enough to read (a 50 MB answer must not make a 7 MB reason)."""
    if reason is None or len(reason) <= REASON_CAP:
        return reason
    return reason[:REASON_CAP] + f" ... [{len(reason) - REASON_CAP} more characters]"


@dataclass(frozen=True)
class TrialRecord:
    """One trial: the request, the answer, its verdict and (after the closed loop) its rollout.

    Attributes:
        interface, command, trial: which trial (see :func:`trial_key`).
        status: ``ok`` (the model answered) or ``error`` (the tool failed; retried by ``--resume``).
        raw_text: the answer, at most RAW_TEXT_CAP characters; ``raw_truncated`` says it was cut.
        finish_reason: the server's (``length`` means the answer hit ``max_tokens``).
        verdict, reason: ``correct``/``incorrect``/``noanswer`` and why (None for errors).
        sim: the closed-loop result (``ClosedLoopResult.as_dict()``), None when not executed.
        controller: which controller executed it.
        extra: further fields of the evaluation (``Evaluation.as_record()``) kept as they are, so the
            judge can grow a field without a new schema.
        schema_version: this layout's version (SCHEMA_VERSION).
    """

    interface: str
    command: int
    trial: int
    status: str
    model: str | None = None
    provider: str | None = None
    temperature: float | None = None
    seed: int | None = None
    prompt_version: str | None = None
    request_key: str | None = None
    error: str | None = None
    raw_text: str | None = None
    raw_truncated: bool = False
    finish_reason: str | None = None
    usage: dict = field(default_factory=dict)
    latency_s: float | None = None
    retries: int | None = None
    replayed: bool | None = None
    model_id: str | None = None
    parse_status: str | None = None
    template: list | None = None
    velocity: float | None = None
    verdict: str | None = None
    reason: str | None = None
    parsed: dict = field(default_factory=dict)
    sim: dict | None = None
    controller: dict | None = None
    extra: dict = field(default_factory=dict)
    schema_version: int = SCHEMA_VERSION

    @property
    def key(self) -> str:
        return trial_key(self.interface, self.command, self.trial)

    def to_dict(self) -> dict:
        """The record as a plain dict (with its key as ``id``), the form the summaries consume."""
        d = asdict(self)
        return dict(d.pop("extra"), id=self.key, **d)

    @classmethod
    def build(cls, **values: Any) -> TrialRecord:
        """A record from named values; names that are not fields go to ``extra``."""
        names = {f.name for f in fields(cls)} - {"extra"}
        extra = dict(values.pop("extra", None) or {})
        extra.update({k: values.pop(k) for k in list(values) if k not in names})
        return cls(extra=extra, **values)

    @classmethod
    def from_dict(cls, data: Any, where: str = "record") -> TrialRecord:
        """Check and build a record; ``where`` (file:line) names it in the error."""
        if not isinstance(data, dict):
            raise RunFolderError(f"{where}: not a JSON object (found {type(data).__name__})")
        version = data.get("schema_version", 0)  # 0: written before the schema was versioned
        if not isinstance(version, int) or version > SCHEMA_VERSION:
            raise RunFolderError(f"{where}: schema_version {version!r} is newer than this toolkit's "
                                 f"({SCHEMA_VERSION}); upgrade saytap-eval to read it")
        missing = [k for k in ("interface", "command", "trial", "status") if k not in data]
        if missing:
            raise RunFolderError(f"{where}: not a trial record (missing {', '.join(missing)})")
        if not isinstance(data["interface"], str) or not all(
                isinstance(data[k], int) and not isinstance(data[k], bool) for k in ("command", "trial")):
            raise RunFolderError(f"{where}: interface must be a string and command/trial integers")
        for k, v in data.items():
            kinds = _FIELD_TYPES.get(k)
            if kinds is not None and not (isinstance(v, kinds) and not (isinstance(v, bool) and bool not in kinds)):
                raise RunFolderError(f"{where}: field {k!r} is a {type(v).__name__}, not "
                                     f"{' or '.join(sorted({_TYPE_NAMES[t] for t in kinds}))}")
        if data["status"] not in ("ok", "error"):
            raise RunFolderError(f"{where}: status {data['status']!r} is neither 'ok' nor 'error'")
        kept = {k: v for k, v in data.items() if k != "id"}
        kept["schema_version"] = SCHEMA_VERSION
        return cls.build(**kept)


_STR, _NUM, _INT = (str, type(None)), (int, float, type(None)), (int, type(None))
# what each field may hold when read back: a hand-edited or foreign line with another type is refused
# here, with its line, instead of crashing the summary or the report later
_FIELD_TYPES: dict[str, tuple[type, ...]] = {
    "status": (str,), "model": _STR, "provider": _STR, "prompt_version": _STR, "request_key": _STR, "error": _STR,
    "raw_text": _STR, "finish_reason": _STR, "model_id": _STR, "parse_status": _STR, "verdict": _STR, "reason": _STR,
    "temperature": _NUM, "velocity": _NUM, "latency_s": _NUM, "seed": _INT, "retries": _INT,
    "raw_truncated": (bool,), "replayed": (bool, type(None)), "usage": (dict,), "parsed": (dict,), "extra": (dict,),
    "template": (list, type(None)), "sim": (dict, type(None)), "controller": (dict, type(None)),
}
_TYPE_NAMES = {str: "a string", int: "a number", float: "a number", bool: "true/false", dict: "an object",
               list: "an array", type(None): "null"}


def jsonable(obj: Any):
    # numpy scalars and arrays reach here from the simulator's results
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")


def clean(obj: Any):
    """NaN/inf become null and lone surrogates U+FFFD, so every file stays strict JSON in valid UTF-8.

    (A surrogate is valid in a JSON escape but not in UTF-8: written as it is it would crash the
    writer, and escaped it would come back on every read; the sanitizer replaced it already, this
    is the last guard for values from elsewhere, such as a hand-edited line read back by --resume.)
    """
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, str):
        return storable(obj)
    if isinstance(obj, dict):
        return {storable(k) if isinstance(k, str) else k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    return obj


def dumps_line(record: TrialRecord) -> str:
    """One responses.jsonl line (with its newline)."""
    body = json.loads(json.dumps(record.to_dict(), default=jsonable))  # ASCII here: a surrogate survives to clean()
    return json.dumps(clean(body), ensure_ascii=False, allow_nan=False) + "\n"


def latest(records: Iterable[TrialRecord]) -> dict[str, TrialRecord]:
    """The last record of every key (a resumed trial supersedes its failed attempt)."""
    out: dict[str, TrialRecord] = {}
    for r in records:
        out[r.key] = r
    return out


