"""``saytap-eval run``: render, sample, parse, build, check, and keep every answer safely.

For each (interface, command, trial) one JSON line is appended to ``responses.jsonl`` and
flushed, so a killed run loses at most the trials in flight; ``--resume`` skips finished keys
and refuses when the experiment's configuration changed.
"""

from __future__ import annotations

import json
import platform
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable, Iterable

from .. import __version__
from ..commands import get_command
from ..evaluate import derive_seed, evaluate
from ..prompts import render, version
from .config import RunConfig
from .providers import ChatRequest, Completion, Provider, ProviderError
from .recordings import RecordingWriter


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
        return f"{self.interface}:{self.command}:{self.trial}"


class ConfigMismatch(Exception):
    """--resume on a folder whose run used a different configuration."""


def plan(cfg: RunConfig) -> list[Job]:
    jobs = []
    for iface in cfg.interfaces:
        for cid in cfg.commands:
            prompt = render(iface, get_command(cid).text)
            for trial in range(cfg.trials):
                jobs.append(Job(iface, cid, trial, prompt, version(prompt), derive_seed(iface, cid, trial)))
    return jobs


def read_records(path: Path) -> list[dict]:
    """Every complete line of a responses file (a torn last line from a kill is skipped)."""
    out = []
    if path.exists():
        for raw in path.read_text(encoding="utf-8").splitlines():
            try:
                out.append(json.loads(raw))
            except json.JSONDecodeError:
                continue
    return out


def latest_by_key(records: Iterable[dict]) -> dict[str, dict]:
    latest: dict[str, dict] = {}
    for r in records:
        latest[f"{r['interface']}:{r['command']}:{r['trial']}"] = r
    return latest


def _record(cfg: RunConfig, job: Job, provider: Provider, comp: Completion | None, error: str | None) -> dict:
    base = {"id": job.key, "request_key": _request(cfg, job).key(), "interface": job.interface, "command": job.command,
            "trial": job.trial, "model": cfg.model,
            "provider": provider.name, "temperature": cfg.temperature, "seed": job.seed,
            "prompt_version": job.prompt_version}
    if comp is None:
        return dict(base, status="error", error=error, raw_text=None, verdict=None, reason=error)
    ev = evaluate(job.interface, get_command(job.command), comp.text, seed=job.seed)
    return dict(base, status="ok", raw_text=comp.text, finish_reason=comp.finish_reason, usage=comp.usage,
                latency_s=round(comp.latency_s, 4), retries=comp.retries, replayed=comp.replayed,
                model_id=comp.model_id, **ev.as_record())


def _request(cfg: RunConfig, job: Job) -> ChatRequest:
    return ChatRequest(model=cfg.model, prompt=job.prompt, temperature=cfg.temperature, max_tokens=cfg.max_tokens,
                       seed=job.seed, trial=job.trial)


def _sample(cfg: RunConfig, provider: Provider, job: Job) -> tuple[Completion | None, str | None]:
    try:
        return provider.complete(_request(cfg, job)), None
    except ProviderError as exc:
        return None, str(exc)


def prepare_out(cfg: RunConfig, out: Path, resume: bool) -> set[str]:
    """Create or check the run folder; return the keys already finished."""
    out.mkdir(parents=True, exist_ok=True)
    cfg_path = out / "config.json"
    if resume:
        if not cfg_path.exists():
            raise ConfigMismatch(f"{out} holds no config.json: it is not a run folder to resume")
        old = json.loads(cfg_path.read_text())["identity"]
        new = json.loads(json.dumps(cfg.identity()))
        changed = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        if changed:
            raise ConfigMismatch(f"refusing to resume {out}: configuration changed in {', '.join(changed)} "
                                 f"(was {', '.join(f'{k}={old.get(k)!r}' for k in changed)})")
        return {k for k, r in latest_by_key(read_records(out / "responses.jsonl")).items() if r["status"] == "ok"}
    if (out / "responses.jsonl").exists():
        raise ConfigMismatch(f"{out} already holds a run; use --resume {out} or another --out")
    return set()


def sample_all(cfg: RunConfig, out: Path, provider: Provider, resume: bool = False,
               recorder: RecordingWriter | None = None, progress: Callable[[int, int], None] | None = None) -> list[dict]:
    """Run every pending job; return the latest record of every key."""
    done = prepare_out(cfg, out, resume)
    meta = {"identity": cfg.identity(), "provider": provider.describe(), "toolkit_version": __version__,
            "python": platform.python_version(), "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}
    if not resume:
        (out / "config.json").write_text(json.dumps(meta, indent=2) + "\n")
    jobs = [j for j in plan(cfg) if j.key not in done]
    total, finished = len(jobs), 0
    with open(out / "responses.jsonl", "a", encoding="utf-8") as fh, \
            ThreadPoolExecutor(max_workers=max(1, cfg.concurrency)) as pool:
        pending: dict[Future, Job] = {}
        queue = iter(jobs)
        try:
            while True:
                while len(pending) < max(1, cfg.concurrency):
                    job = next(queue, None)
                    if job is None:
                        break
                    pending[pool.submit(_sample, cfg, provider, job)] = job
                if not pending:
                    break
                ready, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in ready:
                    job = pending.pop(fut)
                    comp, err = fut.result()  # FatalProviderError propagates from here
                    rec = _record(cfg, job, provider, comp, err)
                    fh.write(json.dumps(rec, ensure_ascii=False) + "\n")
                    fh.flush()
                    if recorder is not None and comp is not None and not comp.replayed:
                        recorder.write(_request(cfg, job), comp, {"interface": job.interface, "command": job.command,
                                                                  "prompt_version": job.prompt_version})
                    finished += 1
                    if progress:
                        progress(finished, total)
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return list(latest_by_key(read_records(out / "responses.jsonl")).values())


def default_out() -> Path:
    from ..paths import results_dir

    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    return results_dir() / f"run-{stamp}-{int(time.time() * 1000) % 1000:03d}"


__all__ = ["Job", "plan", "sample_all", "prepare_out", "read_records", "ConfigMismatch"]
