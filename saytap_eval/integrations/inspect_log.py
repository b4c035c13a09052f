"""An inspect_ai log of a SayTap task -> an ordinary run folder (``saytap-eval import-inspect``).

The log's answers are served to the experiment as a provider (``inspect``, registered only while an
import runs), so the folder is written exactly as ``saytap-eval run`` writes one: the same trial
records (each answer judged again by this toolkit's parser and checker, with the run's trial seed),
the same closed loop, summary and report. Epoch ``e`` of a sample is trial ``e - 1`` of its
command; the model is recorded as ``inspect/<the log's model>`` and the log's path, task and eval
id are the run's provenance. A sample whose prompt is not the one this toolkit renders now (the
prompt changed since the log was written), or that failed in inspect, is an error trial with that
reason, never a silent mismatch.

An imported folder is complete when written; ``--resume`` does not apply to it (import again).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

from saytap_eval.errors import UsageError, require
from saytap_eval.experiment.runner import ExperimentResult, OutputOptions, run_experiment
from saytap_eval.harness.providers import (
    REGISTRY,
    ChatRequest,
    Completion,
    FatalProviderError,
    Provider,
    ProviderError,
    ProviderSpec,
    option,
)
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.runs.config import RunConfig
from saytap_eval.sim.dynamics import check_dynamics

PROVIDER = "inspect"
PACKAGE = "saytap_eval"
FINISH = {"stop": "stop", "max_tokens": "length", "model_length": "length", "content_filter": "content_filter"}


@dataclass(frozen=True)
class InspectLogOptions:
    """The ``inspect`` provider's one option: the log it serves answers from (kept in config.json)."""

    log: str | None = option(None, "--inspect-log", "the inspect_ai log whose answers are imported")


@dataclass(frozen=True)
class ImportOptions:
    """What the import does besides reading the answers (the closed loop and the report)."""

    simulate: bool = True
    sim_seconds: float = 10.0
    dynamics: str = "nominal"
    controller: str | None = None
    reference: bool = True
    report: bool = True
    report_out: Path | None = None


@dataclass(frozen=True)
class LogAnswers:
    """The SayTap answers of one inspect log, by (interface, command, trial)."""

    path: str
    task: str
    interface: str
    model: str
    eval_id: str
    created: str
    structured: bool
    temperature: float | None
    max_tokens: int | None
    answers: dict[tuple[str, int, int], Any]  # -> the log's EvalSample

    @property
    def commands(self) -> tuple[int, ...]:
        return tuple(sorted({c for _, c, _ in self.answers}))

    @property
    def trials(self) -> int:
        return max(t for _, _, t in self.answers) + 1


def read_log(path: Path) -> LogAnswers:
    """Read an inspect log of a ``saytap_eval/<interface>`` task.

    Raises:
        MissingExtra: inspect_ai is not installed (exit 3).
        UsageError: not a readable inspect log, not a SayTap task, or a log without samples.
    """
    require("inspect_ai", "inspect", "saytap-eval import-inspect")
    from inspect_ai.log import read_eval_log

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"inspect log not found: {path}")
    try:
        log = read_eval_log(str(path))
    except Exception as exc:  # inspect raises several kinds for a file that is not its log
        raise UsageError(f"{path}: not a readable inspect log ({type(exc).__name__}: {str(exc)[:200]})") from None
    task = str(log.eval.task_registry_name or log.eval.task)
    meta = (log.eval.metadata or {}).get("saytap") or {}
    interface = meta.get("interface") or task.partition("/")[2]
    if not task.startswith(f"{PACKAGE}/") or interface not in interface_names():
        raise UsageError(f"{path}: task {task!r} is not a SayTap task (saytap_eval/<interface>: "
                         f"{', '.join(interface_names())})")
    if not log.samples:
        raise UsageError(f"{path}: the log holds no samples (status {log.status})")
    answers: dict[tuple[str, int, int], Any] = {}
    for s in log.samples:
        cid = int((s.metadata or {}).get("command", s.id))
        answers[(interface, cid, int(s.epoch) - 1)] = s
    gen = log.plan.config if log.plan is not None else None
    args = log.eval.task_args or {}
    structured = bool(meta.get("structured", str(args.get("structured", "")).lower() in ("true", "1", "yes")))
    return LogAnswers(str(path), task, interface, str(log.eval.model), str(log.eval.eval_id or log.eval.run_id),
                      str(log.eval.created), structured, getattr(gen, "temperature", None),
                      getattr(gen, "max_tokens", None), answers)


def _prompt(sample: Any) -> str | None:
    """The user text a sample sent (its input: a string, or the first user message)."""
    inp = sample.input
    if isinstance(inp, str):
        return inp
    for m in inp or []:
        if getattr(m, "role", None) == "user":
            return m.text
    return None


class InspectLogProvider(Provider):
    """Answers the experiment's requests from an inspect log; calls no model."""

    name = PROVIDER

    def __init__(self, log: LogAnswers):
        self.log = log

    def complete(self, request: ChatRequest) -> Completion:
        md = request.metadata
        key = (md.get("interface"), int(md.get("command")), int(md.get("trial")))
        sample = self.log.answers.get(key)
        if sample is None:
            raise ProviderError(f"the inspect log has no answer for command {key[1]}, epoch {key[2] + 1}")
        if sample.error is not None:
            raise ProviderError(f"the sample failed in inspect: {str(getattr(sample.error, 'message', sample.error))[:300]}")
        if _prompt(sample) != request.prompt:
            raise ProviderError("the log's prompt is not the one this toolkit renders for this command (the prompt "
                                "changed since the log was written); run the task again")
        out = sample.output
        choice = out.choices[0] if out is not None and out.choices else None
        usage = {}
        if out is not None and out.usage is not None:
            usage = {"prompt_tokens": out.usage.input_tokens, "completion_tokens": out.usage.output_tokens,
                     "total_tokens": out.usage.total_tokens}
        return Completion(text=out.completion if out is not None else "",
                          finish_reason=FINISH.get(str(getattr(choice, "stop_reason", "")), None),
                          usage=usage, latency_s=float(getattr(sample, "total_time", None) or 0.0),
                          model_id=(out.model if out is not None and out.model else self.log.model), replayed=True)

    def describe(self) -> dict:
        return {"provider": PROVIDER, "model": self.log.model, "inspect_log": self.log.path, "task": self.log.task,
                "eval_id": self.log.eval_id, "created": self.log.created,
                "generate_config": {"temperature": self.log.temperature, "max_tokens": self.log.max_tokens}}


def _refuse(name: str, opts: Any) -> Provider:
    raise FatalProviderError("inspect/... runs are written by saytap-eval import-inspect LOG --out DIR; import the "
                             "log again rather than resuming")


@contextmanager
def _provider_registered() -> Iterator[None]:
    """The ``inspect`` provider, registered while one import runs (``run`` never offers it)."""
    added = PROVIDER not in REGISTRY
    if added:
        REGISTRY.register(PROVIDER, ProviderSpec(PROVIDER, InspectLogOptions, _refuse, live=False))
    try:
        yield
    finally:
        if added:
            REGISTRY.unregister(PROVIDER)


def import_log(path: Path, out: Path, opts: ImportOptions | None = None,
               say: Callable[..., None] | None = None) -> ExperimentResult:
    """Write the run folder ``out`` from the inspect log ``path`` (closed loop, summary and report included)."""
    opts = opts or ImportOptions()
    say = say or (lambda *a: None)
    if opts.simulate:
        check_dynamics(opts.dynamics)
    log = read_log(Path(path))
    defaults = RunConfig()
    if log.temperature is None:
        say("note: the log sets no temperature (the model's own default was used); the run records "
            f"{defaults.temperature}, the paper's")
    cfg = RunConfig(interfaces=(log.interface,), commands=log.commands, model=f"{PROVIDER}/{log.model}",
                    trials=log.trials, temperature=log.temperature if log.temperature is not None else defaults.temperature,
                    max_tokens=log.max_tokens or defaults.max_tokens, concurrency=1, simulate=opts.simulate,
                    sim_seconds=opts.sim_seconds, structured=log.structured, sim_dynamics=opts.dynamics,
                    sim_controller=opts.controller, sim_reference=opts.reference)
    say(f"importing {len(log.answers)} answers of {log.task} ({log.model}, {len(log.commands)} commands x "
        f"{log.trials} epochs) from {path}")
    with _provider_registered():
        return run_experiment(cfg, options=InspectLogOptions(log=str(path)), provider=InspectLogProvider(log),
                              output=OutputOptions(out=Path(out), report=opts.report, report_out=opts.report_out),
                              say=say)
