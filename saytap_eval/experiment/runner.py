"""The paper's experiment as a Python API (Sec. 4.1): sample, check, simulate, summarize, report.

::

    from saytap_eval import RunConfig, OutputOptions, run_experiment, load_run

    result = run_experiment(RunConfig(interfaces=("ours",), commands=(1, 10)), output=OutputOptions(report=False))
    print(result.summary["interfaces"]["ours"]["basic"]["accuracy"], result.out)
    run = load_run(result.out)

The command line (``saytap-eval run``) only parses its arguments into these objects and maps the
errors to exit codes: :class:`~saytap_eval.errors.UsageError` (2),
:class:`~saytap_eval.errors.ToolError` (3), and ``result.fell`` (1). mujoco and torch are imported
only when the closed loop runs.
"""

from __future__ import annotations

import importlib.util
import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

from saytap_eval.errors import ToolError, UsageError
from saytap_eval.experiment.clips import add_clips
from saytap_eval.experiment.closed_loop import add_closed_loop
from saytap_eval.experiment.feasibility import add_reference
from saytap_eval.harness.providers import FatalProviderError, Provider, get_spec
from saytap_eval.harness.providers import names as provider_names
from saytap_eval.harness.recordings import RecordingWriter, find_set
from saytap_eval.harness.run import default_out, sample_all
from saytap_eval.language.commands import get_command
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.paths import recordings_dir
from saytap_eval.report import write_report
from saytap_eval.report.load import load_run as _load
from saytap_eval.runs.config import RunConfig
from saytap_eval.runs.feasibility import format_reference
from saytap_eval.runs.folder import read_config
from saytap_eval.runs.outputs import baseline_body, compare_baseline, read_baseline, write_outputs
from saytap_eval.runs.summary import format_table
from saytap_eval.sim.controllers.names import REFERENCE, resolve_controller


@dataclass(frozen=True)
class OutputOptions:
    """Where a run goes and what is written besides the run folder.

    Attributes:
        out: the run folder; default a new ``./results/run-<time>/``.
        resume: continue the interrupted run in ``out`` (finished trials are kept).
        report: write the HTML report (default ``./reports/<run>/``).
        report_out: the report's folder instead of the default.
        baseline: a stored summary to compare with; ``ExperimentResult.fell`` lists what fell below it.
        write_baseline: store this run's summary here as a baseline.
        clips: render clips of the closed loop into the run folder for the report (``experiment.clips``).
    """

    out: Path | None = None
    resume: bool = False
    report: bool = True
    report_out: Path | None = None
    baseline: Path | None = None
    write_baseline: Path | None = None
    clips: bool = True


@dataclass(frozen=True)
class ExperimentResult:
    """What a run produced.

    Attributes:
        out: the run folder.
        summary: the run's ``summary.json`` content.
        records: the latest record of every trial, as dicts.
        report: the report page, or None when none was written.
        fell: scores below the baseline (empty without a baseline).
        moved: other differences from the baseline (higher scores, changed noanswer rates).
    """

    out: Path
    summary: dict
    records: list[dict] = field(repr=False)
    report: Path | None = None
    fell: tuple[str, ...] = ()
    moved: tuple[str, ...] = ()


def check_config(cfg: RunConfig) -> None:
    """Refuse a configuration that cannot run, in one line, before anything is written.

    Raises:
        UsageError: unknown interface, command or provider; a model name missing; bad counts.
    """

    unknown = [i for i in cfg.interfaces if i not in interface_names()]
    if unknown or not cfg.interfaces:
        raise UsageError(f"unknown interface {', '.join(unknown) or '(none given)'}; registered: "
                         f"{', '.join(interface_names())}, or all")
    for cid in cfg.commands:
        try:
            get_command(cid)
        except KeyError as exc:
            raise UsageError(exc.args[0]) from None
    if cfg.trials < 1 or cfg.concurrency < 1:
        raise UsageError("trials and concurrency must be at least 1")
    if cfg.provider not in provider_names():
        raise UsageError(f"model {cfg.model!r}: use <provider>/<name> with a provider of "
                         f"{', '.join(provider_names())}, or replay")
    spec = get_spec(cfg.provider)
    if spec.needs_name and not cfg.model_name:
        raise UsageError(f"model {cfg.model!r}: use {cfg.provider}/<name>")
    if cfg.record and not spec.live:
        raise UsageError("recording needs a live model (openai/... or local/...)")
    if cfg.simulate and cfg.sim_seconds <= 0:
        raise UsageError("sim_seconds must be positive")


def provider_options(cfg: RunConfig, options: Any = None) -> Any:
    """The options object of ``cfg``'s provider: ``options`` checked, or the provider's defaults.

    Raises:
        UsageError: options of another provider, or options the provider refuses (a missing GGUF).
    """
    spec = get_spec(cfg.provider)
    opts = spec.options() if options is None else options
    if not isinstance(opts, spec.options):
        raise UsageError(f"the {spec.name} provider takes {spec.options.__name__}, not {type(opts).__name__}")
    try:
        getattr(opts, "check", lambda: None)()
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return opts


def make_provider(cfg: RunConfig, options: Any = None) -> Provider:
    """The provider ``cfg.model`` names, built from its options.

    Raises:
        UsageError: bad options.
        ToolError: the provider cannot start (no key, no recording set, no llama.cpp).
    """
    opts = provider_options(cfg, options)
    return get_spec(cfg.provider).make(cfg.model_name, opts)


def _reference(cfg: RunConfig):
    """The reference controller (``mpc``) when the run walks accepted templates with it too: not when
    asked not to, and not when it already is the run's controller."""
    if not cfg.sim_reference or cfg.sim_controller == REFERENCE:
        return None
    if importlib.util.find_spec("proxsuite") is None:
        raise ToolError("the reference controller needs proxsuite (a dependency of saytap-eval: pip install "
                        "proxsuite); or run without it (--no-reference)")
    return resolve_controller(REFERENCE)


def _check_closed_loop() -> None:
    # mujoco and torch are default dependencies; a --no-deps install may still lack them, and
    # finding that out after minutes of sampling would lose the user's time.
    missing = [m for m in ("mujoco", "torch") if importlib.util.find_spec(m) is None]
    if missing:
        raise ToolError(f"the closed loop needs {' and '.join(missing)} (dependencies of saytap-eval: "
                        f"pip install torch==2.13.0 mujoco); or run without the simulation (--no-sim)")


def _say_start(cfg: RunConfig, opts: Any, say: Callable[..., None]) -> None:
    spec = get_spec(cfg.provider)
    if not spec.live:
        try:
            name = find_set(cfg.model_name or None).name
        except FatalProviderError:
            name = cfg.model_name or "the shipped set"
        say(f"Replaying recorded answers (no model is called): {cfg.provider}/{name}")
    else:
        where = spec.describe(cfg.model_name, opts) if spec.describe else cfg.model_name
        say(f"Sampling live from {cfg.provider}/{where}")


def run_experiment(config: RunConfig | None = None, *, options: Any = None, output: OutputOptions | None = None,
                   provider: Provider | None = None, say: Callable[..., None] | None = None,
                   progress: Callable[[int, int], None] | None = None) -> ExperimentResult:
    """Run the experiment: sample (or replay) every trial, check it, execute it, summarize, report.

    Args:
        config: what to run (default: the shipped recordings, interface ``ours``, all commands).
        options: the provider's options object (``OpenAIOptions``, ``LocalOptions``, ...);
            default the provider's defaults.
        output: the run folder, resume, report and baseline (default: a new folder under ./results).
        provider: a ready provider to use instead of building one from ``config.model`` (tests,
            benchmarks); it is not closed here.
        say: receives progress lines (default: silent).
        progress: called with (finished, total) as answers arrive.

    Returns:
        The run folder, summary, records, report path and any baseline differences.

    Raises:
        UsageError: bad configuration, or a run folder that cannot be used (nothing is lost).
        ToolError: the provider or the closed loop cannot go on; answers received are kept.
        KeyboardInterrupt: finished trials are kept and the run can be resumed.
    """

    cfg = config or RunConfig()
    output = output or OutputOptions()
    say = say or (lambda *a: None)
    check_config(cfg)
    opts = provider_options(cfg, options) if provider is None else options
    if output.resume and output.out is None:
        raise UsageError("resume needs the run folder to continue")
    controller = reference = None
    if cfg.simulate:
        _check_closed_loop()
        # resolved and loaded once, before sampling: a bad name or unreadable weights stop the run here (exit 2)
        controller = resolve_controller(cfg.sim_controller, cfg.sim_policy, envelope=cfg.sim_envelope)
        reference = _reference(cfg)
    baseline = read_baseline(output.baseline) if output.baseline else None
    out = Path(output.out) if output.out else default_out()
    if provider is None:
        _say_start(cfg, opts, say)
    else:
        say(f"Sampling from the given provider {provider.name!r}")
    owned = provider is None
    provider = provider or make_provider(cfg, opts)
    recorder = None
    try:
        if cfg.record:
            desc = provider.describe()
            recorder = RecordingWriter(recordings_dir() / str(desc.get("model", cfg.model)).replace("/", "_"),
                                       dict(desc, temperature=cfg.temperature, max_tokens=cfg.max_tokens,
                                            seeds="derive_seed(interface, command, trial)"))
        try:
            records = sample_all(cfg, out, provider, resume=output.resume, recorder=recorder, progress=progress,
                                 options=opts)
        except FatalProviderError as exc:
            if (out / "responses.jsonl").exists():
                raise ToolError(f"{exc}\nAnswers received so far are kept in {out}") from exc
            raise
    finally:
        if recorder is not None:
            recorder.close()
        if owned:
            provider.close()
    return _finish(cfg, out, records, output, baseline, say, controller, reference)


def _finish(cfg: RunConfig, out: Path, records: list[dict], output: OutputOptions, baseline: dict | None,
            say: Callable[..., None], controller=None, reference=None) -> ExperimentResult:

    provenance = read_config(out)
    if cfg.simulate:
        records = add_closed_loop(records, out, cfg.sim_seconds, say=say, dynamics=cfg.sim_dynamics,
                                  policy=controller, seed=cfg.sim_seed)
        if reference is not None:
            records = add_reference(records, cfg.sim_seconds, reference, dynamics=cfg.sim_dynamics,
                                    seed=cfg.sim_seed, say=say)
        if output.clips:  # after the physics, before the report: re-simulates only the chosen trials
            add_clips(records, out, cfg.sim_seconds, controller, dynamics=cfg.sim_dynamics, seed=cfg.sim_seed, say=say)
    # every setting of a controller that has them (the MPC), by the id its records carry
    described = [c.describe() for c in (controller, reference) if c is not None] if cfg.simulate else []
    settings = {d["settings_id"]: d["settings"] for d in described if d.get("settings_id")}
    summary = write_outputs(out, records, provenance, controller_settings=settings)
    say(format_table(summary))
    if any(e.get("reference") for e in summary.get("interfaces", {}).values()):
        say(format_reference(summary))
    say(f"results: {out}")
    report = None
    if output.report:
        report = write_report([out], Path(output.report_out) if output.report_out else None)
        say(f"report: {report}")
    if output.write_baseline:
        Path(output.write_baseline).write_text(json.dumps(baseline_body(summary), indent=2) + "\n")
        say(f"baseline written: {output.write_baseline}")
    fell, moved = compare_baseline(summary, baseline) if baseline is not None else ([], [])
    return ExperimentResult(out, summary, records, report, tuple(fell), tuple(moved))


ANSWER_FORMATS = ("free", "structured", "both")
"""``run --answer-format``: free text (the paper's setting), JSON-schema structured output, or both."""


def structured_sibling(out: Path) -> Path:
    """Where ``--answer-format both`` puts the structured run: beside the free one, ``<out>-structured``."""
    out = Path(out)
    return out.with_name(out.name + "-structured")


def run_answer_formats(config: RunConfig | None = None, *, options: Any = None, output: OutputOptions | None = None,
                       say: Callable[..., None] | None = None,
                       progress: Callable[[int, int], None] | None = None) -> tuple[ExperimentResult, ExperimentResult]:
    """Run the experiment in free text, then with structured output, and write one report over both.

    Each answer format is its own run folder (a run has one request format, so its identity and
    resume stay simple): ``out`` for free text and :func:`structured_sibling` for structured. The
    report shows both runs side by side and pairs them per command (issue 12: free vs structured is
    a paired comparison of the same model on the same prompts).

    Raises:
        UsageError: ``resume`` or a baseline was asked for (resume each run folder on its own, and
            compare each with its own baseline), or the configuration cannot run.
    """

    cfg = config or RunConfig()
    output = output or OutputOptions()
    if output.resume or output.baseline or output.write_baseline:
        raise UsageError("--answer-format both makes two run folders: resume each with --resume DIR, and compare "
                         "each with its own --baseline (give --answer-format free or structured)")
    # Checked here too (run_experiment checks again, cheaply): a bad setting must stop the job
    # before the free-text run has spent its requests, not between the two runs.
    check_config(cfg)
    base = Path(output.out) if output.out else default_out()
    if structured_sibling(base).exists():
        raise UsageError(f"{structured_sibling(base)} exists already; choose another --out")
    free = run_experiment(replace(cfg, structured=False), options=options, say=say, progress=progress,
                          output=replace(output, out=base, report=False))
    structured = run_experiment(replace(cfg, structured=True), options=options, say=say, progress=progress,
                                output=replace(output, out=structured_sibling(base), report=False))
    report = None
    if output.report:
        report = write_report([free.out, structured.out], Path(output.report_out) if output.report_out else None)
        (say or (lambda *a: None))(f"report: {report}")
    return replace(free, report=report), replace(structured, report=report)


def load_run(path: str | Path):
    """Read a finished run folder back (records, summary, provenance, closed-loop series).

    Raises:
        UsageError: ``path`` is not a finished run folder.
    """

    try:
        return _load(Path(path))
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None


__all__ = ["RunConfig", "OutputOptions", "ExperimentResult", "run_experiment", "run_answer_formats", "load_run",
           "check_config", "make_provider", "provider_options"]
