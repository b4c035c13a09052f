"""Harness benchmark (prints ratios; not a timed test).

1. Overhead per request: the full run pipeline (render, request, parse, check, append) against a
   zero-latency local fake, beside a bare httpx POST to the same fake.
2. 450 requests against a fake with 200 ms latency at concurrency 1, 8 and 32, beside the ideal
   wall time requests * latency / concurrency.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).parent))
from fake_openai import FakeOpenAI  # noqa: E402
from saytap_eval import OpenAIOptions, OutputOptions, RunConfig, run_experiment  # noqa: E402


def run_pipeline(url: str, concurrency: int, trials: int = 5) -> tuple[float, int]:
    """The experiment as users run it (``run_experiment``), sampling only: no simulation, no report."""
    cfg = RunConfig(interfaces=("ours", "gait", "sinusoid"), commands=tuple(range(1, 31)), trials=trials,
                    model="openai/fake", concurrency=concurrency, simulate=False)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        res = run_experiment(cfg, options=OpenAIOptions(base_url=url), output=OutputOptions(out=Path(d) / "run", report=False))
        return time.perf_counter() - t0, len(res.records)


def main() -> None:
    fake = FakeOpenAI(0.0)
    with httpx.Client() as c:
        body = {"model": "fake", "messages": [{"role": "user", "content": "x"}]}
        c.post(fake.url + "/chat/completions", json=body)
        n, t0 = 300, time.perf_counter()
        for _ in range(n):
            c.post(fake.url + "/chat/completions", json=body)
        bare = (time.perf_counter() - t0) / n
    wall, n_req = run_pipeline(fake.url, concurrency=1)
    fake.close()
    per = wall / n_req
    print(f"overhead: pipeline {per * 1e3:.2f} ms/request vs bare httpx POST {bare * 1e3:.2f} ms "
          f"(ratio {per / bare:.2f}x; harness overhead {max(0.0, per - bare) * 1e3:.2f} ms/request)")
    latency = 0.2
    fake = FakeOpenAI(latency)
    print(f"{'concurrency':>11} {'requests':>8} {'wall s':>8} {'ideal s':>8} {'wall/ideal':>10}")
    for conc in (1, 8, 32):
        wall, n_req = run_pipeline(fake.url, concurrency=conc)
        ideal = n_req * latency / conc
        print(f"{conc:>11} {n_req:>8} {wall:>8.2f} {ideal:>8.2f} {wall / ideal:>10.2f}")
    fake.close()


if __name__ == "__main__":
    main()
