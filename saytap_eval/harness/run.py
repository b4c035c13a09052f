"""``saytap-eval run``: render, sample, parse, build, check, and keep every answer safely.

For each (interface, command, trial) one TrialRecord is appended to ``responses.jsonl`` and
flushed (see :mod:`saytap_eval.runs.folder`), so a killed run loses at most the trials in flight;
``--resume`` skips finished keys and refuses when the experiment's identity changed: its options,
the prompt versions, the parser/checker version or the toolkit version.

Requests run on daemon threads, so Ctrl-C returns at once: finished trials are already on disk,
the ones in flight are abandoned (and done again by ``--resume``).
"""

from __future__ import annotations

import hashlib
import platform
import queue
import sys
import threading
import time
from collections import Counter
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Callable, Iterable

from saytap_eval import __version__
from saytap_eval.errors import StorageError, is_storage_error, printable, resume_hint
from saytap_eval.harness.providers import ChatRequest, Completion, FatalProviderError, Provider, ProviderError
from saytap_eval.harness.recordings import RecordingWriter
from saytap_eval.harness.redact import sanitize, sanitize_answer, sanitize_completion, secrets_from_env
from saytap_eval.language.commands import get_command
from saytap_eval.language.interfaces import get_interface
from saytap_eval.language.judge import derive_seed, evaluate, judge_version, trial_key
from saytap_eval.language.prompts import render, version
from saytap_eval.language.structured import response_format
from saytap_eval.paths import results_dir
from saytap_eval.runs.config import RunConfig, option_dests
from saytap_eval.runs.folder import (
    RAW_TEXT_CAP,
    RunFolderError,
    RunLock,
    TrialLog,
    TrialRecord,
    cap_reason,
    cap_text,
    check_out_folder,
    latest,
    read_config,
    read_trials,
    write_config,
)

# Stop early when this many trials in a row failed in the tool and none succeeded: a dead endpoint
# must not cost hours of retries (the trials are resumable).
STOP_AFTER_FAILURES = 10
# How long a fatal error or Ctrl-C waits for answers already in flight before giving up on them.
DRAIN_S = 1.5


@dataclass(frozen=True)
class Job:
    interface: str
    command: int
    trial: int
    prompt: str
    prompt_version: str
    seed: int

    @property
    def key(self) -> str:
        return trial_key(self.interface, self.command, self.trial)


class ConfigMismatch(RunFolderError):
    """--resume on a folder whose run used a different configuration (exit 2)."""


class RunFailed(FatalProviderError):
    """Every trial so far failed in the tool (exit 3); the message summarizes the errors."""


def plan(cfg: RunConfig) -> list[Job]:
    jobs = []
    for iface in cfg.interfaces:
        for cid in cfg.commands:
            prompt = render(iface, get_command(cid).text)
            for trial in range(cfg.trials):
                jobs.append(Job(iface, cid, trial, prompt, version(prompt), derive_seed(iface, cid, trial)))
    return jobs


def run_identity(cfg: RunConfig) -> dict:
    """Everything that defines the experiment: the options and the versions of what they run."""
    prompts: dict[str, list[str]] = {}
    for iface in cfg.interfaces:
        prompts[iface] = [version(render(iface, get_command(cid).text)) for cid in cfg.commands]
    return dict(cfg.identity(),
                prompt_versions={k: hashlib.sha256(" ".join(v).encode()).hexdigest()[:12] for k, v in prompts.items()},
                judge_version=judge_version(), toolkit_version=__version__)


def identity_changes(old: dict, new: dict) -> list[str]:
    """What differs between a stored identity and this run's, one readable phrase each."""
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if a == b:
            continue
        if k == "prompt_versions" and isinstance(a, dict) and isinstance(b, dict):
            for iface in sorted(set(a) | set(b)):
                if a.get(iface) != b.get(iface):
                    out.append(f"the {iface} prompt (version {a.get(iface)} -> {b.get(iface)})")
        elif k == "judge_version":
            out.append(f"the parser/checker code (version {a} -> {b})")
        elif k == "toolkit_version":
            out.append(f"the toolkit version ({a} -> {b})")
        else:
            out.append(f"{k} (was {a!r}, now {b!r})")
    return out


def _secrets(provider: Provider) -> list[str]:
    return secrets_from_env(provider.describe().get("api_key_env"), "OPENAI_API_KEY")


def _record(cfg: RunConfig, job: Job, provider: Provider, comp: Completion | None, error: str | None) -> TrialRecord:
    base = dict(interface=job.interface, command=job.command, trial=job.trial, request_key=_request(cfg, job).key(),
                model=cfg.model, provider=provider.name, temperature=cfg.temperature, seed=job.seed,
                prompt_version=job.prompt_version, structured=cfg.structured)
    if comp is None:
        error = cap_reason(sanitize(str(error), _secrets(provider)))
        return TrialRecord.build(status="error", error=error, reason=error, **base)
    text = sanitize_answer(comp.text, _secrets(provider)) if isinstance(comp.text, str) else ""
    problem = comp.content_error or (None if isinstance(comp.text, str) else
                                     f"the provider returned a {type(comp.text).__name__}, not text")
    try:
        ev = evaluate(job.interface, get_command(job.command), "" if problem else text, seed=job.seed).as_record()
    except Exception as exc:  # a bug in a parser or checker must not lose the trial or the run
        ev = {"parse_status": "error", "verdict": "noanswer",
              "reason": f"internal error while judging the answer: {type(exc).__name__}: {exc}"}
    if problem:
        ev["reason"] = problem
    stored, truncated = cap_text(text, RAW_TEXT_CAP)
    ev["reason"] = cap_reason(ev.get("reason"))
    return TrialRecord.build(status="ok", raw_text=stored, raw_truncated=truncated, finish_reason=comp.finish_reason,
                       usage=comp.usage or {}, latency_s=round(comp.latency_s, 4), retries=comp.retries,
                       replayed=comp.replayed, model_id=comp.model_id, **base, **ev)


def _request(cfg: RunConfig, job: Job) -> ChatRequest:
    return ChatRequest(model=cfg.model, prompt=job.prompt, temperature=cfg.temperature, max_tokens=cfg.max_tokens,
                       seed=job.seed, trial=job.trial,
                       metadata={"interface": job.interface, "command": job.command, "trial": job.trial},
                       response_format=_response_format(job.interface) if cfg.structured else None)


def _response_format(interface: str) -> dict | None:
    return response_format(get_interface(interface))


def _sample(cfg: RunConfig, provider: Provider, job: Job) -> tuple[Completion | None, str | None]:
    try:
        return provider.complete(_request(cfg, job)), None
    except ProviderError as exc:
        return None, str(exc)


def prepare_out(cfg: RunConfig, out: Path, resume: bool, warn: Callable[[str], None] | None = None) -> set[str]:
    """Check the run folder (nothing is touched when it is refused); return the keys already finished."""
    check_out_folder(out, resume)
    if resume:
        old = read_config(out)["identity"]
        changed = identity_changes(old, _json_roundtrip(run_identity(cfg)))
        if changed:
            raise ConfigMismatch(f"refusing to resume {out}: configuration changed in {'; '.join(changed)}")
        return {k for k, r in latest(read_trials(out, repair=True, warn=warn)).items() if r.status == "ok"}
    return set()


def _json_roundtrip(d: dict) -> dict:
    import json

    return json.loads(json.dumps(d))


def _worker(jobs: queue.Queue[Job], results: queue.Queue, stop: threading.Event, cfg: RunConfig,
            provider: Provider) -> None:
    # The worker hands each result over and waits until the main thread has judged it before it takes
    # the next job: the stop rule (STOP_AFTER_FAILURES) is decided there, and a worker that ran ahead
    # would send requests the rule has already ruled out (under load, several more than one).
    judged = threading.Event()
    while not stop.is_set():
        try:
            job = jobs.get_nowait()
        except queue.Empty:
            return
        judged.clear()
        try:
            comp, err = _sample(cfg, provider, job)
            results.put((job, comp, err, None, judged))
        except BaseException as exc:  # FatalProviderError, or a bug: the main thread decides
            results.put((job, None, None, exc, judged))
        while not judged.wait(0.05) and not stop.is_set():
            pass


def error_digest(records: Iterable[dict | TrialRecord], top: int = 3) -> str:
    """The most common tool errors with their counts, for a one-screen message."""
    errs = Counter((r.error if isinstance(r, TrialRecord) else r.get("error")) or "unknown error" for r in records
                   if (r.status if isinstance(r, TrialRecord) else r.get("status")) == "error")
    parts = [f"{n} x {msg}" for msg, n in errs.most_common(top)]
    if len(errs) > top:
        parts.append(f"and {len(errs) - top} other errors")
    return "; ".join(parts)


def sample_all(cfg: RunConfig, out: Path, provider: Provider, resume: bool = False,
               recorder: RecordingWriter | None = None, progress: Callable[[int, int], None] | None = None,
               warn: Callable[[str], None] | None = None, options: Any = None) -> list[dict]:
    """Run every pending job; return the latest record of every key (as dicts).

    ``options`` (the provider's options object) is kept in config.json so ``--resume DIR`` can
    rebuild the run without the options being given again.

    Raises:
        RunFolderError: the folder is refused or holds a broken file (nothing was requested).
        FatalProviderError: the provider cannot go on; answers received until then are kept.
        RunFailed: the first STOP_AFTER_FAILURES trials all failed in the tool.
        KeyboardInterrupt: Ctrl-C; finished trials are kept, the run is resumable.
    """
    warn = warn or (lambda m: print(f"saytap-eval: warning: {printable(m)}", file=sys.stderr, flush=True))
    out = Path(out)
    check_out_folder(out, resume)  # refuse before creating or locking anything
    try:
        return _sample_all(cfg, out, provider, resume, recorder, progress, warn, options)
    except OSError as exc:
        if not is_storage_error(exc):
            raise
        # a full disk or a revoked permission: one line that says what is kept, not a traceback
        raise StorageError(f"cannot write {exc.filename or out}: {exc.strerror}; {resume_hint(out)}") from None


def _sample_all(cfg: RunConfig, out: Path, provider: Provider, resume: bool, recorder: RecordingWriter | None,
                progress: Callable[[int, int], None] | None, warn: Callable[[str], None], options: Any) -> list[dict]:
    with RunLock(out):
        done = prepare_out(cfg, out, resume, warn)  # again under the lock: another process may have won
        if not resume:
            write_config(out, {"identity": run_identity(cfg), "provider": provider.describe(),
                               "provider_options": option_dests(options) if options is not None else {},
                               "toolkit_version": __version__, "python": platform.python_version(),
                               "started": datetime.now(UTC).isoformat(timespec="seconds")})
        jobs = [j for j in plan(cfg) if j.key not in done]
        _sample_jobs(cfg, out, provider, jobs, recorder, progress)
        records = list(latest(read_trials(out, warn=warn)).values())
        if records and all(r.status == "error" for r in records):
            raise RunFailed(f"all {len(records)} trials failed in the tool ({error_digest(records)})")
        return [r.to_dict() for r in records]


def _sample_jobs(cfg: RunConfig, out: Path, provider: Provider, jobs: list[Job],
                 recorder: RecordingWriter | None, progress: Callable[[int, int], None] | None) -> None:
    total, finished, ok, failed_in_row = len(jobs), 0, 0, 0
    if progress:
        progress(0, total)  # show the bar before the first answer comes back
    todo: queue.Queue = queue.Queue()
    for j in jobs:
        todo.put(j)
    results: queue.Queue = queue.Queue()
    stop = threading.Event()
    threads = [threading.Thread(target=_worker, args=(todo, results, stop, cfg, provider), daemon=True,
                                name=f"saytap-sample-{i}") for i in range(max(1, min(cfg.concurrency, total)))]
    for t in threads:
        t.start()
    fatal: BaseException | None = None
    deadline: float | None = None
    with TrialLog(out) as log:
        try:
            while finished < total:
                if fatal is not None and (time.monotonic() > deadline or not any(t.is_alive() for t in threads)):
                    break
                try:
                    job, comp, err, exc, judged = results.get(timeout=0.1)
                except queue.Empty:
                    continue
                try:
                    if exc is not None:
                        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
                            raise exc
                        if not isinstance(exc, FatalProviderError):
                            # a bug in a provider: record it against the trial instead of losing the run
                            err = f"internal error in provider {provider.name}: {type(exc).__name__}: {exc}"
                        elif fatal is None:
                            # the message may quote the server (an error body): cleaned like any field
                            fatal, deadline = _clean_fatal(exc, _secrets(provider)), time.monotonic() + DRAIN_S
                            stop.set()
                            continue
                        else:
                            continue
                    comp = _keep(cfg, provider, log, recorder, job, comp, err)
                    finished += 1
                    ok += comp is not None
                    failed_in_row = 0 if comp is not None else failed_in_row + 1
                    if progress:
                        progress(finished, total)
                    if fatal is None and ok == 0 and failed_in_row >= STOP_AFTER_FAILURES:
                        stop.set()
                        fatal = RunFailed(f"the first {failed_in_row} trials all failed in the tool, so the run stopped "
                                          f"({error_digest(_recent(out, failed_in_row))})")
                        deadline = time.monotonic() + DRAIN_S
                finally:
                    judged.set()  # after the stop decision: the worker checks stop before its next job
        except KeyboardInterrupt:
            stop.set()
            print(f"\nsaytap-eval: interrupted after {finished} of {total} answers; they are kept in {out}; "
                  f"continue with: saytap-eval run --resume {out}", file=sys.stderr, flush=True)
            raise
        except BaseException:
            stop.set()
            raise
    if fatal is not None:
        raise fatal


def _keep(cfg: RunConfig, provider: Provider, log: TrialLog, recorder: RecordingWriter | None, job: Job,
          comp: Completion | None, err: str | None) -> Completion | None:
    """Write one finished trial (and its recording); return the answer as kept."""
    if comp is not None:  # every field of the answer, whichever provider sent it
        comp = sanitize_completion(comp, _secrets(provider))
    log.write(_record(cfg, job, provider, comp, err))
    if recorder is not None and comp is not None and not comp.replayed:
        recorder.write(_request(cfg, job), comp, {"interface": job.interface, "command": job.command,
                                                  "prompt_version": job.prompt_version, "structured": cfg.structured})
    return comp


def _clean_fatal(exc: BaseException, secrets: list[str]) -> BaseException:
    clean = sanitize(str(exc), secrets)
    if clean == str(exc):
        return exc
    try:
        return type(exc)(clean)
    except Exception:  # an error class with another signature: the generic one, same exit code
        return FatalProviderError(clean)


def _recent(out: Path, n: int) -> list[TrialRecord]:
    return read_trials(out)[-n:]


def default_out() -> Path:
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    return results_dir() / f"run-{stamp}-{int(time.time() * 1000) % 1000:03d}"


def read_records(path: Path) -> list[dict]:
    """Every record of a run folder (or its responses.jsonl) as dicts; a torn last line is skipped."""
    folder = Path(path).parent if Path(path).name.endswith(".jsonl") else Path(path)
    return [r.to_dict() for r in read_trials(folder)]


def latest_by_key(records: Iterable[dict]) -> dict[str, dict]:
    return {trial_key(r["interface"], r["command"], r["trial"]): r for r in records}


__all__ = ["Job", "plan", "sample_all", "prepare_out", "read_records", "ConfigMismatch", "RunFailed", "run_identity",
           "judge_version", "error_digest"]
