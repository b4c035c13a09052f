"""Score one raw model answer: parse -> build the template -> run the command's checker."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from .checkers import NOANSWER, Verdict, run_checker
from .commands import Command
from .interfaces import get_interface
from .runfolder import trial_key
from .structured import read_answer
from .template import Template, TemplateError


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
            ``unreadable`` (saytap_eval/structured.py).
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
