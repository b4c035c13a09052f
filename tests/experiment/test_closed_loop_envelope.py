"""A controller with an envelope stands on its declined cells in a real run: the records name the cell,
the summary counts declines apart from falls, and the feasibility label says declined."""

import json
import shutil

import pandas as pd
import pytest

from saytap_eval.cli.main import main
from saytap_eval.paths import policy_dir
from saytap_eval.sim.controllers import envelope as E

pytestmark = pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller in policy/")


def test_a_declining_controller_stands_and_the_run_counts_it(tmp_path):
    pytest.importorskip("mujoco")
    from saytap_eval.sim.controllers.default import default_policy_path

    weights = tmp_path / "ctl" / "policy.pt"
    weights.parent.mkdir()
    shutil.copy(default_policy_path(), weights)
    # made here for the test, not measured: every moving cell "fell" on all its draws, so all are declined;
    # every standing cell has draws without a fall, so none is declined (not even as unseen)
    counts = {E.Cell(s, f, shape): (10 if s > 0 else 0, 10) for s in E.SPEEDS for f in (False, True)
              for shape in E.SHAPES}
    E.Envelope(counts, weights_sha256=E.sha256(weights), source={"note": "made by hand in a test"}).write(weights.parent)
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "1,10", "--sim-seconds", "2", "--quiet", "--out", str(out),
                 "--no-report", "--policy", str(weights)]) == 0
    recs = [json.loads(line) for line in (out / "responses.jsonl").read_text().splitlines()]
    ran = [r for r in recs if r.get("sim")]
    moving = [r for r in ran if abs(float(r["velocity"])) > 0.2]
    assert moving, "commands 1 and 10 ask for motion"
    assert all(r["sim"]["declined"] for r in moving) and all(not r["sim"]["fell"] for r in moving)
    assert all(r["sim"]["realized_verdict"] != "correct" for r in moving)  # standing does not trot
    assert all(r["sim"]["realized_reason"].startswith(f"declined ({r['sim']['declined']})") for r in moving)
    assert {r["sim"]["declined_ground"] for r in moving} == {"falls"}  # every moving cell fell, by construction
    assert all(r["controller"]["declines"] == sorted(c.name for c in counts if c.speed > 0) for r in ran)
    grounds = ran[0]["controller"]["envelope"]  # the grounds besides the cells, which the cell list does not show
    assert grounds == dict(schema_version=E.SCHEMA_VERSION, unseen_cells=True, t_range=None, novelty_threshold=None)
    cl = json.loads((out / "summary.json").read_text())["interfaces"]["ours"]["closed_loop"]["all"]
    assert cl["declined"] == len(moving)
    scores = pd.read_csv(out / "scores.csv")
    assert scores["declined"].notna().sum() == len(moving)
    # the same weights without their envelope: every template walked, and a run of its own identity
    plain = tmp_path / "plain"
    assert main(["run", "--interface", "ours", "--commands", "1,10", "--sim-seconds", "2", "--quiet", "--out", str(plain),
                 "--no-report", "--policy", str(weights), "--no-envelope"]) == 0
    recs = [json.loads(line) for line in (plain / "responses.jsonl").read_text().splitlines()]
    assert not any(r["sim"].get("declined") for r in recs if r.get("sim"))
    assert all("declines" not in r["controller"] and "envelope" not in r["controller"] for r in recs if r.get("sim"))
    assert json.loads((plain / "config.json").read_text())["identity"]["sim_envelope"] is False
    assert "sim_envelope" not in json.loads((out / "config.json").read_text())["identity"]


def test_no_envelope_does_not_read_the_file(tmp_path):
    from saytap_eval.errors import UsageError
    from saytap_eval.sim.controllers.default import default_policy_path
    from saytap_eval.sim.controllers.names import resolve_controller

    weights = tmp_path / "policy.pt"
    shutil.copy(default_policy_path(), weights)
    (tmp_path / E.FILE).write_text("{broken")
    with pytest.raises(UsageError, match="cannot be read as JSON"):
        resolve_controller(path=weights)
    assert resolve_controller(path=weights, envelope=False).envelope is None
