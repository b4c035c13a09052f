"""`saytap-eval run` on bad input: a clear message, exit 2, and nothing already written is lost."""

import json

from saytap_eval.cli.main import main

REPLAY = ["run", "--no-sim", "--no-report", "--quiet"]


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(REPLAY + ["--interface", "nope"]) == 2
    assert "registered: ours, gait, sinusoid" in capsys.readouterr().err
    assert main(REPLAY + ["--commands", "1,x"]) == 2
    assert main(REPLAY + ["--commands", "99"]) == 2
    assert main(REPLAY + ["--model", "gpt-4"]) == 2
    assert main(REPLAY + ["--model", "local/x"]) == 2
    assert "needs --gguf" in capsys.readouterr().err


def test_resume_with_another_configuration_is_refused_and_keeps_the_run(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--out", str(out)]) == 0
    before = (out / "responses.jsonl").read_text()
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-4", "--resume", str(out)]) == 2
    assert "configuration changed in commands" in capsys.readouterr().err
    assert (out / "responses.jsonl").read_text() == before
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--out", str(out)]) == 2  # would overwrite
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--resume", str(out)]) == 0
    assert len((out / "responses.jsonl").read_text().splitlines()) == 15


def test_the_sim_seed_is_part_of_the_runs_identity_and_resume_keeps_it(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(REPLAY + ["--interface", "ours", "--commands", "1", "--sim-seed", "3", "--out", str(out)]) == 0
    assert json.loads((out / "config.json").read_text())["identity"]["sim_seed"] == 3
    assert main(REPLAY + ["--resume", str(out)]) == 0  # the run's own seed, not the default 0
    assert main(REPLAY + ["--sim-seed", "4", "--resume", str(out)]) == 2
    assert "sim_seed" in capsys.readouterr().err
    plain = tmp_path / "plain"
    assert main(REPLAY + ["--interface", "ours", "--commands", "1", "--out", str(plain)]) == 0
    assert "sim_seed" not in json.loads((plain / "config.json").read_text())["identity"]  # seed 0: as before the option


def test_first_line_says_replay(tmp_path, capsys):
    assert main(["run", "--no-sim", "--no-report", "--commands", "1", "--out", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("Replaying recorded answers")
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["interfaces"]["ours"]["basic"]["trials"] == 5


def test_provider_options_belong_to_their_provider(capsys):
    assert main(REPLAY + ["--model", "openai/x", "--gguf", "m.gguf"]) == 2
    assert "--gguf is an option of the local provider, not of openai" in capsys.readouterr().err
    assert main(REPLAY + ["--record"]) == 2
    assert "recording needs a live model" in capsys.readouterr().err


def test_the_api_runs_the_experiment_and_load_run_reads_it_back(tmp_path, no_network):
    from saytap_eval import OutputOptions, RunConfig, load_run, run_experiment

    res = run_experiment(RunConfig(commands=(1, 10), simulate=False), output=OutputOptions(out=tmp_path / "r", report=False))
    assert res.out == tmp_path / "r" and not res.fell and res.report is None
    assert res.summary["interfaces"]["ours"]["basic"]["trials"] == 10 and len(res.records) == 10
    assert load_run(res.out).summary["interfaces"] == res.summary["interfaces"]


def test_outputs_go_to_the_working_directory(tmp_path, monkeypatch, no_network):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--no-sim", "--quiet", "--commands", "1"]) == 0
    runs = list((tmp_path / "results").glob("run-*/summary.json"))
    assert len(runs) == 1 and list((tmp_path / "reports").glob("*/index.html"))


def test_a_registered_provider_is_used_by_name(tmp_path):
    from fakes import FakeProvider
    from saytap_eval import OutputOptions, RunConfig, run_experiment
    from saytap_eval.harness import providers

    spec = providers.register(providers.ProviderSpec("fake", providers.ReplayOptions, lambda name, opts: FakeProvider()))
    try:
        assert "fake" in providers.names()
        res = run_experiment(RunConfig(model="fake/any", interfaces=("ours", "gait"), commands=(1,), simulate=False),
                             output=OutputOptions(out=tmp_path / "r", report=False))
        assert res.summary["interfaces"]["gait"]["basic"]["trials"] == 5
        assert json.loads((tmp_path / "r" / "config.json").read_text())["provider"]["provider"] == "fake"
    finally:
        providers.REGISTRY.unregister(spec.name)


def test_closed_loop_dependencies_are_checked_before_sampling(tmp_path, monkeypatch, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "mujoco" else real(name, *a))
    assert main(["run", "--quiet", "--commands", "1", "--out", str(tmp_path / "r")]) == 3
    assert "the closed loop needs mujoco" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_missing_extra_names_it():
    import pytest

    from saytap_eval.errors import MissingExtra, require

    with pytest.raises(MissingExtra, match=r"pip install 'saytap-eval\[train\]'"):
        require("no_such_module_for_saytap", "train", "saytap-eval train")


def test_provider_plugins_come_from_the_entry_point_group(tmp_path, monkeypatch, capsys):
    from fakes import FakeProvider
    from saytap_eval import registry as plugins
    from saytap_eval.harness import providers

    spec = providers.ProviderSpec("plugged", providers.ReplayOptions, lambda name, opts: FakeProvider())
    found = {"plugged": plugins.Plugin("saytap_eval.providers", "plugged", "pkg:SPEC", "pkg", "1.0", spec)}
    monkeypatch.setattr(plugins, "entry_points", lambda group: found if group == "saytap_eval.providers" else {})
    plugins.reset()  # forget what an earlier test loaded
    assert providers.names()[-1] == "plugged"
    assert main(REPLAY + ["--model", "plugged/x", "--commands", "1", "--out", str(tmp_path / "r")]) == 0

    found["plugged"] = plugins.Plugin("saytap_eval.providers", "plugged", "pkg:OOPS", "pkg", "1.0", object())
    plugins.reset()
    assert main(REPLAY + ["--commands", "1", "--out", str(tmp_path / "s")]) == 3
    assert "plugin 'plugged'" in capsys.readouterr().err
    monkeypatch.undo()
    plugins.reset()
