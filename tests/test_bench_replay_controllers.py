"""bench/replay_controllers.py: its tally of realized answers and falls, on hand-made run folders."""

import importlib.util
from pathlib import Path

import pytest

from saytap_eval.runfolder import TrialRecord, write_trials

ROOT = Path(__file__).resolve().parents[1]


def _mod():
    spec = importlib.util.spec_from_file_location("replay_controllers", ROOT / "bench" / "replay_controllers.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _trial(k, verdict, realized=None, fell=False, interface="ours"):
    sim = None if realized is None else {"status": "fell" if fell else "ok", "fell": fell, "realized_verdict": realized}
    return TrialRecord.build(interface=interface, command=1, trial=k, status="ok", verdict=verdict, sim=sim)


def test_tally_counts_accepted_realized_and_falls_per_interface_and_format(tmp_path):
    mod = _mod()
    free, structured = tmp_path / "a", tmp_path / "a-structured"
    for f in (free, structured):
        f.mkdir()
    write_trials(free, [_trial(0, "correct", "correct"), _trial(1, "correct", "incorrect", fell=True),
                        _trial(2, "incorrect", "correct", fell=True), _trial(3, "noanswer"),
                        _trial(0, "correct", "correct", interface="gait")])
    write_trials(structured, [_trial(0, "correct", "incorrect")])
    t = mod.tally([free, structured])
    assert t[("ours", "free")] == dict(accepted=2, realized=1, falls_accepted=1, falls=2)
    assert t[("gait", "free")] == dict(accepted=1, realized=1, falls_accepted=0, falls=0)
    assert t[("ours", "structured")] == dict(accepted=1, realized=0, falls_accepted=0, falls=0)
    text = mod.markdown({"ref": t, "new": {("ours", "free"): dict(accepted=2, realized=2, falls_accepted=0, falls=0)}})
    rows = {tuple(c.strip() for c in line.strip("|").split("|"))[:2]: line for line in text.splitlines()[2:]}
    assert "| 1 | 2 | 2.00 | 1 / 2 | 0 / 0 |" in rows[("ours", "free")] and "| new x ref |" in text
    assert "| 2 | 2 | 1.00 | 1 / 2 | 0 / 0 |" in rows[("all", "both")]  # totals: 2 + 1 + 0 realized by ref
    assert "| 0 | 0 | - |" in rows[("ours", "structured")]  # no ratio to a reference that realized none


def test_a_bad_policy_argument_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        _mod().main(["--out", str(tmp_path / "o"), "--policy", "x=/no/such.pt"])
    assert exc.value.code == 2 and "NAME=POLICY_PT" in capsys.readouterr().err and not (tmp_path / "o").exists()
