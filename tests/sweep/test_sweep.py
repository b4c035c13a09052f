"""Sweeps (issue 25): the grid file, cells as run folders, skip and resume on rerun, a lost worker's
cell redone, sweep.csv and the report, and the local and Ray executors giving the same numbers.

The small grid: the shipped recorded answers of two commands (two trials each, interfaces ours and
gait) under two controllers x two dynamics presets, 2 s of physics per rollout.
"""

import csv
import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

from saytap_eval.cli.main import main
from saytap_eval.errors import UsageError
from saytap_eval.report.load import load_run
from saytap_eval.runs.folder import RESPONSES, SUMMARY, read_config
from saytap_eval.sweep import executors
from saytap_eval.sweep.cell import cell_dir
from saytap_eval.sweep.grid import cells, load_grid, parse_grid
from saytap_eval.sweep.run import run_sweep

GRID = {
    "axes": {"models": ["replay"], "interfaces": ["ours,gait"], "controllers": ["default", "paper"],
             "dynamics": ["nominal", "damped"], "commands": ["1,10"], "trials": [2]},
    "options": {"sim_seconds": 2.0},
}
GRID_TOML = """
[axes]
models = ["replay"]
interfaces = ["ours,gait"]
controllers = ["default", "paper"]
dynamics = ["nominal", "damped"]
commands = ["1,10"]
trials = [2]

[options]
sim_seconds = 2.0
"""
KILLER = Path(__file__).with_name("killer.py")


def _csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """The small grid, swept once with the local executor (two processes at once)."""
    out = tmp_path_factory.mktemp("sweep") / "local"
    lines: list[str] = []
    result = run_sweep(parse_grid(GRID, "test-grid"), out, executor="local", jobs=2, say=lines.append)
    return result, lines


def test_grid_cells_are_named_from_their_own_axes():
    grid = parse_grid(GRID, "g")
    cs = cells(grid)
    assert len(cs) == 4 and len({c.name for c in cs}) == 4
    assert cs[0].name == "replay_ours+gait_free_default_nominal_s0_1+10_t2"
    assert cs[0].config.sim_controller is None  # "default" is a plain run's controller: same identity
    assert cs[-1].config.sim_controller == "paper" and cs[-1].config.sim_dynamics == "damped"
    assert all(c.config.interfaces == ("ours", "gait") and c.config.commands == (1, 10) for c in cs)
    assert all(not c.config.sim_reference for c in cs)  # off unless the grid asks
    assert grid.varying() == ["controller", "dynamics"]
    # a seed axis sets the closed loop's seed; at 0 it leaves the identity as it was
    seeded = cells(parse_grid({"axes": {"seeds": [0, 3], "commands": ["1"]}}, "g"))
    assert [c.config.sim_seed for c in seeded] == [0, 3]
    assert "sim_seed" not in seeded[0].config.identity() and seeded[1].config.identity()["sim_seed"] == 3
    # a grown grid keeps the names its cells had
    grown = parse_grid({**GRID, "axes": {**GRID["axes"], "dynamics": ["nominal", "damped", "slippery"]}}, "g")
    assert {c.name for c in cs} <= {c.name for c in cells(grown)}


@pytest.mark.parametrize("body, words", [
    ({"axes": {"controler": ["paper"]}}, "unknown axis 'controler'"),
    ({"axes": {"controllers": ["nope"]}}, "unknown controller 'nope'"),
    ({"axes": {"dynamics": ["icy"]}}, "axes.dynamics"),
    ({"axes": {"answer_formats": ["both"]}}, "list the two"),
    ({"axes": {"seeds": [1.5]}}, "not a whole number"),
    ({"axes": {"commands": ["1,1"]}}, "twice"),
    ({"axes": {"trials": []}}, "non-empty list"),
    ({"options": {"sim_seconds": 0}}, "options.sim_seconds"),
    ({"options": {"speed": 1}}, "unknown option 'speed'"),
    ({"providers": {"openai": {"base_ur": "x"}}}, "unknown option 'base_ur'"),
    ({"axes": {"models": ["openai"]}}, "openai/<name>"),
])
def test_bad_grids_are_refused_in_one_line(body, words):
    with pytest.raises(UsageError) as e:
        parse_grid(body, "g.toml")
    assert words in str(e.value) and "g.toml" in str(e.value)


def test_cli_refuses_a_bad_grid_before_any_work(tmp_path, capsys):
    grid = tmp_path / "bad.toml"
    grid.write_text("[axes]\ncontrollers = ['nope']\n")
    assert main(["sweep", str(grid), "--out", str(tmp_path / "out")]) == 2
    assert "unknown controller 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2


def test_ray_executor_without_ray_is_one_line_naming_the_extra(tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ray" else real(name, *a))
    grid = tmp_path / "g.toml"
    grid.write_text(GRID_TOML)
    assert main(["sweep", str(grid), "--executor", "ray", "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pip install 'saytap-eval[ray]'" in err
    assert not (tmp_path / "out").exists()


def test_the_example_grid_parses():
    grid = load_grid(Path(__file__).parents[2] / "bench" / "sweeps" / "example.toml")
    cs = cells(grid)
    assert len(cs) == 4 and grid.varying() == ["controller", "dynamics"]
    assert {c.config.sim_controller for c in cs} == {None, "paper"}


def test_every_cell_is_an_ordinary_run_folder(local_sweep):
    result, lines = local_sweep
    assert not result.failed and len(result.results) == 4
    assert {r["status"] for r in result.results} == {"done"}
    for cell in result.cells:
        run = load_run(cell_dir(result.out, cell.name))  # what `saytap-eval report` reads
        assert set(run.summary["interfaces"]) == {"ours", "gait"}
        assert read_config(run.path)["identity"]["sim_dynamics"] == cell.axes["dynamics"]
        assert (result.out / "reports" / cell.name / "index.html").is_file()
    assert any("4 cells; 0 finished already" in line for line in lines)


def test_sweep_csv_has_a_row_per_cell_and_interface_with_intervals(local_sweep):
    result, _ = local_sweep
    rows = _csv(result.csv)
    assert len(rows) == 8  # 4 cells x 2 interfaces (basic commands only)
    assert {(r["controller"], r["dynamics"]) for r in rows} == {(c, d) for c in ("default", "paper")
                                                                for d in ("nominal", "damped")}
    for r in rows:
        assert r["kind"] == "basic" and r["trials_scored"] == "4"
        for k in ("accuracy", "realized_accuracy"):
            assert 0 <= float(r[k]) <= 1
        assert r["accuracy_lo"] != "" and r["realized_hi"] != ""
        assert (result.out / r["report"]).is_file()
    # the answers are the same recordings in every cell: template accuracy does not depend on the robot
    for iface in ("ours", "gait"):
        assert len({r["accuracy"] for r in rows if r["interface"] == iface}) == 1
    page = result.page.read_text()
    assert "controller x dynamics" in page and 'class="heat"' in page
    assert page.count('href="reports/') == 8 and "<script" not in page


def test_rerun_skips_finished_cells(local_sweep, tmp_path):
    result, _ = local_sweep
    copy = tmp_path / "again"
    shutil.copytree(result.out, copy)
    before = {c.name: (cell_dir(copy, c.name) / SUMMARY).stat().st_mtime_ns for c in result.cells}
    lines: list[str] = []
    again = run_sweep(parse_grid(GRID, "test-grid"), copy, jobs=2, say=lines.append)
    assert again.results == [] and sorted(again.skipped) == sorted(before)
    assert {c.name: (cell_dir(copy, c.name) / SUMMARY).stat().st_mtime_ns for c in again.cells} == before
    assert _csv(again.csv) == _csv(result.csv)
    assert any("4 finished already" in line for line in lines)


def test_a_half_finished_cell_is_resumed_by_its_own_resume(local_sweep, tmp_path):
    result, _ = local_sweep
    copy = tmp_path / "half"
    shutil.copytree(result.out, copy)
    victim = result.cells[1].name
    folder = cell_dir(copy, victim)
    (folder / SUMMARY).unlink()
    lines = (folder / RESPONSES).read_text().splitlines(keepends=True)
    (folder / RESPONSES).write_text("".join(lines[:3]) + lines[3][:40])  # a torn last line, as a kill leaves it
    again = run_sweep(parse_grid(GRID, "test-grid"), copy, jobs=1)
    assert [(r["name"], r["status"], r["resumed"]) for r in again.results] == [(victim, "done", True)]
    assert _csv(again.csv) == _csv(result.csv)


def test_a_killed_worker_loses_only_its_cell_and_the_rerun_redoes_it(local_sweep, tmp_path, monkeypatch):
    result, _ = local_sweep
    copy = tmp_path / "killed"
    shutil.copytree(result.out, copy)
    victim, other = result.cells[0].name, result.cells[3].name
    for name in (victim, other):
        shutil.rmtree(cell_dir(copy, name))
    monkeypatch.setattr(executors, "WORKER_COMMAND", [sys.executable, str(KILLER)])
    monkeypatch.setenv("SAYTAP_TEST_VICTIM", victim)
    first = run_sweep(parse_grid(GRID, "test-grid"), copy, jobs=2)
    assert [r["name"] for r in first.failed] == [victim]
    assert first.failed[0]["status"] == "lost" and "SIGKILL" in first.failed[0]["error"]
    assert [r["status"] for r in first.results if r["name"] == other] == ["done"]
    assert (cell_dir(copy, victim) / RESPONSES).exists() and not (cell_dir(copy, victim) / SUMMARY).exists()
    assert victim not in {r["cell"] for r in _csv(first.csv)} and "not finished: " + victim in first.page.read_text()
    monkeypatch.setattr(executors, "WORKER_COMMAND", [sys.executable, "-m", "saytap_eval.sweep.cell"])
    again = run_sweep(parse_grid(GRID, "test-grid"), copy, jobs=2)
    assert [(r["name"], r["status"], r["resumed"]) for r in again.results] == [(victim, "done", True)]
    assert _csv(again.csv) == _csv(result.csv)


def test_cli_sweep_list_and_a_failed_cell_exit_3(local_sweep, tmp_path, capsys, monkeypatch):
    result, _ = local_sweep
    copy = tmp_path / "cli"
    shutil.copytree(result.out, copy)
    shutil.rmtree(cell_dir(copy, result.cells[2].name))
    grid = tmp_path / "g.toml"
    grid.write_text(GRID_TOML)
    assert main(["sweep", str(grid), "--out", str(copy), "--list"]) == 0
    out = capsys.readouterr().out
    assert out.count("done ") == 3 and out.count("todo ") == 1
    monkeypatch.setattr(executors, "WORKER_COMMAND", [sys.executable, str(KILLER)])
    monkeypatch.setenv("SAYTAP_TEST_VICTIM", result.cells[2].name)
    assert main(["sweep", str(grid), "--out", str(copy), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert "1 of 4 cells did not finish" in err and "run the same command again" in err


def test_a_cell_of_another_configuration_is_refused(local_sweep, tmp_path):
    result, _ = local_sweep
    copy = tmp_path / "changed"
    shutil.copytree(result.out, copy)
    changed = {**GRID, "options": {"sim_seconds": 3.0}}  # same names, other rollouts
    with pytest.raises(UsageError) as e:
        run_sweep(parse_grid(changed, "test-grid"), copy)
    assert "another configuration" in str(e.value) and "sim_seconds" in str(e.value)


def test_ray_local_mode_gives_the_same_cells_and_numbers(local_sweep, tmp_path):
    ray = pytest.importorskip("ray")
    result, _ = local_sweep
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        out = run_sweep(parse_grid(GRID, "test-grid"), tmp_path / "ray", executor="ray")
    finally:
        ray.shutdown()
    assert not out.failed and {r["status"] for r in out.results} == {"done"}
    assert [c.name for c in out.cells] == [c.name for c in result.cells]
    assert _csv(out.csv) == _csv(result.csv)  # every number, interval and link alike
