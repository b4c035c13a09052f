"""bench/replay_controllers.py: its tally of realized answers and falls, on hand-made run folders."""

import pytest

from saytap_eval.runs.folder import TrialRecord, write_trials


@pytest.fixture
def mod(bench_script):
    return bench_script("replay_controllers")


def _trial(k, verdict, realized=None, fell=False, interface="ours", rows=("1111", "0011", "1100", "1111")):
    sim = None if realized is None else {"status": "fell" if fell else "ok", "fell": fell, "realized_verdict": realized}
    return TrialRecord.build(interface=interface, command=1, trial=k, status="ok", verdict=verdict, sim=sim,
                             template=list(rows), velocity=0.5)


def test_tally_counts_accepted_realized_and_falls_per_interface_and_format(mod, tmp_path):
    free, structured = tmp_path / "a", tmp_path / "a-structured"
    for f in (free, structured):
        f.mkdir()
    write_trials(free, [_trial(0, "correct", "correct"), _trial(1, "correct", "incorrect", fell=True, rows=("1111",) * 4),
                        _trial(4, "correct", "correct"),  # trial 0's template again: one more trial, no new walk
                        _trial(2, "incorrect", "correct", fell=True), _trial(3, "noanswer"),
                        _trial(0, "correct", "correct", interface="gait")])
    write_trials(structured, [_trial(0, "correct", "incorrect")])
    t = mod.tally(mod.executed([free, structured]))
    assert t[("ours", "free")] == dict(accepted=3, realized=2, falls_accepted=1, falls=2, distinct=2, distinct_realized=1)
    assert t[("gait", "free")] == dict(accepted=1, realized=1, falls_accepted=0, falls=0, distinct=1, distinct_realized=1)
    assert t[("ours", "structured")] == dict(accepted=1, realized=0, falls_accepted=0, falls=0, distinct=1,
                                             distinct_realized=0)
    new = {("ours", "free"): dict(accepted=3, realized=3, falls_accepted=0, falls=0, distinct=2, distinct_realized=2)}
    text = mod.markdown({"ref": t, "new": new})
    rows = {tuple(c.strip() for c in line.strip("|").split("|"))[:2]: line for line in text.splitlines()[2:]}
    assert "| 3 (2) | 2 (1) | 3 (2) | 1.50 | 1 / 2 | 0 / 0 |" in rows[("ours", "free")] and "| new x ref |" in text
    assert "| 5 (4) | 3 (2) | 3 (2) | 1.00 | 1 / 2 | 0 / 0 |" in rows[("all", "both")]  # totals over the rows
    assert "| 0 (0) | 0 (0) | - |" in rows[("ours", "structured")]  # no ratio to a reference that realized none


def test_paired_compares_distinct_templates_walked_by_both(mod, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for f in (a, b):
        f.mkdir()
    t1, t2, t3 = ("1111",) * 4, ("0101",) * 4, ("1010",) * 4
    write_trials(a, [_trial(0, "correct", "correct", rows=t1), _trial(1, "correct", "correct", rows=t1),
                     _trial(2, "correct", "correct", rows=t2), _trial(3, "correct", "incorrect", rows=t3)])
    write_trials(b, [_trial(0, "correct", "correct", rows=t1), _trial(1, "correct", "correct", rows=t1),
                     _trial(2, "correct", "incorrect", rows=t2), _trial(3, "correct", "incorrect", rows=t3)])
    wa, wb = mod.walks(mod.executed([a])), mod.walks(mod.executed([b]))
    assert len(wa) == 3 and sum(wa.values()) == 2  # t1's two trials are one walk
    r = mod.paired(wa, wb)
    assert (r["templates"], r["both"], r["only_ref"], r["only_other"], r["p"]) == (3, 1, 1, 0, 1.0)
    assert "| b | 3 | 1 | 1 | 0 | 1.000 |" in mod.paired_markdown("a", {"a": wa, "b": wb})


def test_a_bad_policy_argument_is_a_usage_error(mod, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        mod.main(["--out", str(tmp_path / "o"), "--policy", "x=/no/such.pt"])
    assert exc.value.code == 2 and "NAME=POLICY_PT" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_a_folder_of_another_controllers_run_is_refused_not_reused(mod, tmp_path, capsys):
    from saytap_eval.runs.folder import write_config

    weights = tmp_path / "w.pt"
    weights.write_bytes(b"")
    (tmp_path / "o" / "a").mkdir(parents=True)
    write_config(tmp_path / "o" / "a", {"identity": {"sim_policy": "other.pt", "sim_seconds": 10.0}})
    with pytest.raises(SystemExit) as exc:
        mod.main(["--out", str(tmp_path / "o"), "--policy", f"a={weights}"])
    assert exc.value.code == 2 and "holds a run of other.pt" in capsys.readouterr().err
    for bad in ("a/b", "a b", ""):
        with pytest.raises(SystemExit):
            mod.main(["--out", str(tmp_path / "o"), "--policy", f"{bad}={weights}"])
    with pytest.raises(SystemExit):
        mod.main(["--out", str(tmp_path / "o"), "--policy", f"x={weights}", "--policy", f"x={weights}"])


def test_reference_walked_counts_the_controllers_walks_among_the_references(mod, tmp_path):
    """Issue 20's replayed goal: of the accepted templates the reference walks, the share this controller walks."""
    f = tmp_path / "a"
    f.mkdir()
    t1, t2, t3 = ("1111",) * 4, ("0101",) * 4, ("1010",) * 4

    def with_ref(k, rows, mine, ref):
        r = _trial(k, "correct", mine, rows=rows)
        r.extra["reference"] = {"realized_verdict": ref}
        return r

    write_trials(f, [with_ref(0, t1, "correct", "correct"), with_ref(1, t1, "correct", "correct"),
                     with_ref(2, t2, "incorrect", "correct"),   # the learned controller's failure
                     with_ref(3, t3, "correct", "incorrect"),   # the reference cannot: not counted
                     _trial(4, "incorrect", "correct", rows=t1)])  # rejected answers never count
    got = mod.reference_walked(mod.executed([f]))
    assert got == dict(trials=3, walked=2, distinct=2, distinct_walked=1)


def test_named_policies_are_checked_pairs_in_order(mod, tmp_path):
    # the loaded script put bench/ on the path, as running it does
    from _args import named_policies

    a, b = tmp_path / "a.pt", tmp_path / "b.pt"
    a.write_bytes(b"x")
    b.write_bytes(b"x")

    def error(msg):
        raise SystemExit(msg)

    assert list(named_policies([f"v4={a}", f"dagger+ppo={b}"], error).items()) == [("v4", str(a)), ("dagger+ppo", str(b))]
    for bad, why in ((f"{a}", "expected NAME=POLICY_PT"), (f"v 4={a}", "expected"), ("v4=/no/such.pt", "existing file"),
                     (None, "given twice")):
        texts = [f"v4={a}", f"v4={b}"] if bad is None else [bad]
        with pytest.raises(SystemExit, match=why):
            named_policies(texts, error)


def test_reference_falls_split_a_controllers_falls_by_whether_the_reference_fell_too(mod, tmp_path):
    """A fall where the reference falls as well is the pattern's limit; one where it stays up is the controller's."""
    f = tmp_path / "a"
    f.mkdir()

    def fallen(k, ref_fell, verdict="correct"):
        r = _trial(k, verdict, "incorrect", fell=True, rows=(f"{k:04b}",) * 4)
        if ref_fell is not None:
            r.extra["reference"] = {"realized_verdict": "incorrect", "fell": ref_fell}
        return r

    walked = _trial(5, "correct", "correct")  # a walk that did not fall, where the reference fell
    walked.extra["reference"] = {"realized_verdict": "incorrect", "fell": True}
    write_trials(f, [fallen(0, True), fallen(1, True), fallen(2, False), fallen(3, None),
                     fallen(4, False, verdict="incorrect"),  # a rejected answer's fall is not counted
                     walked, _trial(6, "correct", "correct")])  # nor walks that did not fall
    got = mod.reference_falls(mod.executed([f]))
    assert got == dict(falls=4, reference_fell=2, reference_up=1, unknown=1, reference_falls=3, realized_there=1)


def test_declines_count_the_trials_an_envelope_stood_on(mod, tmp_path):
    folder = tmp_path / "a"
    folder.mkdir()
    stood = _trial(0, "correct", "incorrect")
    stood.sim.update(declined="1 m/s, flight, pronk", declined_ground="falls")
    stood.extra["reference"] = {"realized_verdict": "correct"}
    wrong = _trial(1, "incorrect", "incorrect")
    wrong.sim.update(declined="1 m/s, flight, pronk", declined_ground="falls")
    far = _trial(3, "correct", "incorrect")
    far.sim.update(declined="1 m/s, flight, other: 0.281 from every training draw (over 0.083)", declined_ground="novelty")
    write_trials(folder, [stood, wrong, far, _trial(2, "correct", "correct")])
    d = mod.declines(mod.executed([folder]))
    assert d == dict(all=3, accepted=2, reference_walks=1,
                     cells={"1 m/s, flight, pronk": 1, "1 m/s, flight, other: far from every training draw": 1})


def test_a_folder_whose_declines_do_not_say_their_ground_is_refused(mod, tmp_path, capsys):
    from saytap_eval.runs.folder import write_config

    weights = tmp_path / "w.pt"
    weights.write_bytes(b"")
    pair = [tmp_path / "o" / "a", tmp_path / "o" / "a-structured"]
    for folder in pair:
        folder.mkdir(parents=True)
        write_config(folder, {"identity": {"sim_policy": str(weights), "sim_seconds": 10.0}})
        old = _trial(0, "correct", "incorrect")
        old.sim["declined"] = "1 m/s, flight, other: 0.281 from every training draw (over 0.083)"
        write_trials(folder, [old])
        (folder / "summary.json").write_text("{}")
    with pytest.raises(SystemExit) as exc:
        mod.main(["--out", str(tmp_path / "o"), "--policy", f"a={weights}"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "sim.declined_ground" in err and "remove it" in err
    assert len(mod.executed(pair)) == 2  # reading them is not refused (bench/replay_falls.py counts falls only)


def test_the_rule_needs_more_realized_both_ways_and_fewer_falls_both_ways(mod):
    v4 = dict(accepted=201, realized=128, falls_accepted=1, falls=23, distinct=129, distinct_realized=76)
    student = dict(v4, realized=161, distinct_realized=98, falls_accepted=0, falls=143)
    met, lines = mod.rule(v4, student)
    assert not met and lines[-1] == "falls, all executed: 143 < 23? no" and lines[0].endswith("yes")
    assert mod.rule(v4, dict(student, falls=22))[0]
    assert not mod.rule(v4, dict(student, falls=22, falls_accepted=1))[0]  # a tie in falls is not fewer
    assert mod.rule(v4, dict(student, falls=22, realized=128))[0]  # a tie in realized is at least as many
    assert mod.totals({("a", "free"): dict(v4), ("b", "free"): dict(v4)})["falls"] == 46


def test_seeds_are_summed_and_a_template_under_another_seed_is_another_walk(mod, tmp_path):
    assert mod.folders(tmp_path, "v4") == [tmp_path / "v4", tmp_path / "v4-structured"]  # seed 0: the folders as before
    assert mod.folders(tmp_path, "v4", 2) == [tmp_path / "v4-seed2", tmp_path / "v4-seed2-structured"]
    a = dict(accepted=2, realized=1, falls_accepted=0, falls=1, distinct=1, distinct_realized=1)
    got = mod.summed([{("ours", "free"): a}, {("ours", "free"): a, ("gait", "free"): a}])
    assert got[("ours", "free")] == dict(accepted=4, realized=2, falls_accepted=0, falls=2, distinct=2, distinct_realized=2)
    assert got[("gait", "free")] == a
    nested = mod.summed([dict(all=1, cells={"x": 1}), dict(all=2, cells={"x": 1, "y": 3})])
    assert nested == dict(all=3, cells={"x": 2, "y": 3})
    folder = tmp_path / "a"
    folder.mkdir()
    write_trials(folder, [_trial(0, "correct", "correct")])
    t = mod.executed([folder])
    assert len(mod.seeded_walks({0: t, 1: t})) == 2  # one template, two initial states


def test_a_bad_seed_list_is_a_usage_error(mod, tmp_path, capsys):
    weights = tmp_path / "w.pt"
    weights.write_bytes(b"")
    for bad, why in (("0,x", "comma-separated whole numbers"), ("0,0", "distinct"), ("-1", "not negative")):
        with pytest.raises(SystemExit) as exc:
            mod.main(["--out", str(tmp_path / "o"), "--policy", f"a={weights}", "--seeds", bad])
        assert exc.value.code == 2 and why in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_a_folder_of_another_seed_is_refused(mod, tmp_path, capsys):
    from saytap_eval.runs.folder import write_config

    weights = tmp_path / "w.pt"
    weights.write_bytes(b"")
    (tmp_path / "o" / "a-seed1").mkdir(parents=True)
    write_config(tmp_path / "o" / "a-seed1", {"identity": {"sim_policy": str(weights), "sim_seconds": 10.0, "sim_seed": 2}})
    with pytest.raises(SystemExit) as exc:
        mod.main(["--out", str(tmp_path / "o"), "--policy", f"a={weights}", "--seeds", "1"])
    assert exc.value.code == 2 and "seed 2), not" in capsys.readouterr().err
