"""The judge: one raw model answer -> parse -> build the template -> the command's checker.

Also the identities a verdict hangs on: the trial key, the per-trial seed and the judge's version
(the hash of every source file a verdict depends on, computed, not listed).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from saytap_eval.language import checkers
from saytap_eval.language.checkers import run_checker
from saytap_eval.language.checkers.base import NOANSWER, Verdict
from saytap_eval.language.commands import Command
from saytap_eval.language.interfaces import get_interface
from saytap_eval.language.structured import read_answer
from saytap_eval.language.template import Template, TemplateError
from saytap_eval.paths import prompts_dir


@dataclass(frozen=True)
class Evaluation:
    """The outcome for one answer.

    Attributes:
        parse_status: ``ok`` or ``error`` (the reason is then in ``reason``).
        template: the built Template, or None when the answer could not be read.
        verdict: ``correct``, ``incorrect`` or ``noanswer``.
        reason: the checker's (or parser's) explanation.
        fields: what the parser read (rows, gait, sinusoid parameters).
        answer_format: how the answer was read: ``schema_valid``, ``repaired``, ``free_text`` or
            ``unreadable`` (saytap_eval/language/structured.py).
    """

    parse_status: str
    template: Template | None
    verdict: str
    reason: str
    fields: dict
    answer_format: str = "free_text"

    def as_record(self) -> dict:
        return {
            "parse_status": self.parse_status,
            "template": self.template.rows() if self.template is not None else None,
            "velocity": self.template.velocity if self.template is not None else None,
            "verdict": self.verdict,
            "reason": self.reason,
            "parsed": self.fields,
            "answer_format": self.answer_format,
        }


def trial_key(interface: str, command: int, trial: int) -> str:
    """The one spelling of a trial's identity, ``interface:command:trial``, used everywhere."""
    return f"{interface}:{int(command)}:{int(trial)}"


def derive_seed(interface: str, command_id: int, trial: int) -> int:
    """A stable 31-bit seed per (interface, command, trial), for sampling and builders."""
    key = trial_key(interface, command_id, trial).encode()
    return int.from_bytes(hashlib.sha256(key).digest()[:4], "big") & 0x7FFFFFFF


def evaluate(interface: str, command: Command, text: str, seed: int = 0) -> Evaluation:
    """Parse ``text`` with the interface's parser and judge it with the command's checker.

    Never raises on model text: an unreadable answer is a ``noanswer`` verdict with a reason.
    """
    iface = get_interface(interface)
    parsed, form = read_answer(iface, text or "")  # the JSON form or the free-text form
    if not parsed.ok:
        return Evaluation("error", None, NOANSWER, parsed.error or "unreadable answer", {}, form)
    try:
        template = iface.build(parsed, seed=seed)
    except TemplateError as exc:
        return Evaluation("error", None, NOANSWER, f"not a valid template: {exc}", parsed.fields, form)
    verdict: Verdict = run_checker(command.checker, template, command.params)
    return Evaluation("ok", template, verdict.verdict, verdict.reason, parsed.fields, form)


def judge_sources() -> list[Path]:
    """Every file a verdict depends on: the language core's sources (``checkers/`` included, wherever
    it is installed) and the prompt templates, in a stable order."""

    core = Path(__file__).resolve().parent
    roots = [core, Path(checkers.__file__).resolve().parent]
    files = {f for root in roots for f in root.rglob("*.py")}
    files |= set(prompts_dir().glob("*.j2"))
    return sorted(files, key=lambda f: (f.parent.name, f.name, str(f)))


@lru_cache(maxsize=1)
def judge_version() -> str:
    """A version id of the code that turns an answer into a verdict: the sha256 of ``judge_sources()``.

    Any edit to how answers are read or judged changes it, so a resumed run never mixes verdicts
    of two judges. Files are hashed by their name inside their folder, so a checkout and an installed
    wheel give the same id.
    """
    return sources_digest(judge_sources())


def sources_digest(files: list[Path]) -> str:
    """12 hex digits of the sha256 over ``files`` (each named by its folder and file name, then its bytes)."""
    h = hashlib.sha256()
    for f in files:
        h.update(f"{f.parent.name}/{f.name}".encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:12]
