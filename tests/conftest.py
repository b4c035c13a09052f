"""Fixtures shared by every test: the hand-written answers on the path, and one no-network guard."""

import socket
import sys
from pathlib import Path

import pytest

# Hand-written fixtures live in tests/handwritten; make them importable as `handwritten` (and fakes.py).
sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture
def no_network(monkeypatch):
    """Fail any outgoing connection (TCP or UDP connect, IPv4/IPv6, and name lookups) during the test."""
    def refuse(*a, **k):
        raise AssertionError("the test tried to open a network connection")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket.socket, "connect_ex", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    monkeypatch.setattr(socket, "getaddrinfo", refuse)


@pytest.fixture
def tiny_distill():
    """A factory of tiny distillation settings (one worker, 4 robots, 32 labels a round, a small MLP):
    they check the machinery, not a student's quality. Keywords override fields."""
    from dataclasses import replace

    from saytap_eval.sim.train.distill import DistillConfig, default_config

    base = DistillConfig(sim=replace(default_config().sim, num_envs=4), betas=(1.0, 0.5), labels_per_round=32,
                         workers=1, epochs=1, batch_size=16, hidden=(32, 16))
    return lambda **kw: replace(base, **kw)


@pytest.fixture
def bench_script():
    """Import a script of ``bench/`` by name (the scripts are run as files, not a package)."""
    import importlib.util

    def load(name: str):
        spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "bench" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    return load


@pytest.fixture
def bench_refuses(bench_script, monkeypatch, capsys):
    """``refuses(name, simulate, argv)``: run ``bench/<name>.py``'s main with ``argv``; it must exit 2
    without calling its function ``simulate`` (a bad option is refused before any simulation). Its stderr."""
    def refuses(name: str, simulate: str, argv: list[str]) -> str:
        script = bench_script(name)
        monkeypatch.setattr(sys, "argv", [f"{name}.py", *argv])
        monkeypatch.setattr(script, simulate, lambda *a, **k: pytest.fail("simulated after a bad option"))
        with pytest.raises(SystemExit) as exc:
            script.main()
        assert exc.value.code == 2
        return capsys.readouterr().err

    return refuses


@pytest.fixture
def bench_frame():
    """A factory of controller-benchmark rows (``benchmark.csv``'s columns): a 10 s wide-suite trot that
    meets its goals, each dict of ``rows`` overriding fields of one row; ``goals_met`` computed."""
    import numpy as np
    import pandas as pd

    from saytap_eval.sim.benchmark import run as bench

    base = dict(suite="wide", dynamics="nominal", family="TROT", case="TROT T=10 duty=0.5", T=10, duty=0.5, velocity=0.5,
                seed=0, seconds=10.0, contact_agreement=0.95, chance_agreement=0.5, contact_kappa=0.9, stance_recall=0.95,
                swing_recall=0.95, mean_vx=0.5, vx_error=0.05, heading_drift_deg=-4.0, lateral_drift_m=0.2,
                fall_time_s=np.nan, steps=500, fell=False, status="ok")

    def make(rows):
        df = pd.DataFrame([dict(base, **r) for r in rows])
        df["goals_met"] = bench.goals_met(df)
        return df
    return make
