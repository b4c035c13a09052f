"""Summary metrics of issue 12: pass^k / pass@k, tokens, answer forms, prices and costs, the paired test."""

import json

import pandas as pd
import pytest

from saytap_eval.runs.summary import (
    costs,
    load_prices,
    mcnemar_exact,
    paired_comparison,
    pass_k,
    scores_frame,
    summarize,
)


def rec(iface, cid, trial, verdict, tokens=(100, 10), model="m1", **extra):
    return dict({"interface": iface, "command": cid, "trial": trial, "status": "ok", "verdict": verdict,
                 "model": f"openai/{model}", "usage": {"prompt_tokens": tokens[0], "completion_tokens": tokens[1]}},
                **extra)


def frame(spec, iface="ours", **extra):
    """spec: {command: "CCI.." one letter per trial, C correct, I incorrect, N noanswer}."""
    words = {"C": "correct", "I": "incorrect", "N": "noanswer"}
    return scores_frame([rec(iface, c, t, words[v], **extra) for c, s in spec.items() for t, v in enumerate(s)])


def test_pass_all_and_pass_any():
    got = pass_k(frame({1: "CCCCC", 2: "CICCC", 3: "IIIII", 4: "NNNNC"}))
    assert got["k"] == 5 and got["commands"] == 4
    assert got["pass_all_k"] == 0.25 and got["pass_any_k"] == 0.75


def test_per_command_scores_carry_the_pass_k_shares():
    from saytap_eval.runs.summary import per_command

    pc = per_command(frame({1: "CCCCC", 2: "CICCC", 3: "IIIII"})).set_index("command")
    assert pc["all_correct"].tolist() == [True, False, False] and pc["any_correct"].tolist() == [True, True, False]


def test_pass_k_leaves_out_commands_with_fewer_scored_trials():
    got = pass_k(frame({1: "CCC", 2: "CC"}))
    assert got == {"k": 3, "pass_all_k": 1.0, "pass_any_k": 1.0, "commands": 1, "commands_short": 1}


def test_summary_carries_pass_k_tokens_and_answer_forms():
    records = [rec("ours", 1, t, "correct", answer_format="schema_valid", structured=True) for t in range(3)]
    records += [rec("ours", 26, t, "noanswer", tokens=(50, 5), answer_format="unreadable", structured=True)
                for t in range(3)]
    s = summarize(scores_frame(records))
    e = s["interfaces"]["ours"]
    assert e["basic"]["pass_all_k"] == 1.0 and e["extended"]["pass_any_k"] == 0.0
    assert e["tokens"] == {"input": 450, "output": 45} and s["tokens"] == {"input": 450, "output": 45}
    assert e["per_command"]["26"]["tokens"] == {"input": 150, "output": 15}
    assert e["answer_formats"] == {"schema_valid": 3, "unreadable": 3}
    assert e["noanswer_rate_structured"] == 0.5 and e["noanswer_rate_free"] is None


def test_mcnemar_exact_matches_the_binomial_tail():
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)
    assert mcnemar_exact(1, 9) == pytest.approx(2 * 11 / 1024)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    assert mcnemar_exact(5, 5) == 1.0


def test_paired_comparison_cells_and_test():
    a = frame({1: "CCCCC", 2: "CCCII", 3: "IIIII", 4: "CCCCC", 5: "IIIII"})
    b = frame({1: "CCCCC", 2: "IIIII", 3: "CCCCC", 4: "IICCC", 5: "IIIII", 6: "CCCCC"})
    got = paired_comparison(a, b)["ours"]
    assert (got["both"], got["only_a"], got["only_b"], got["neither"]) == (2, 1, 1, 1)
    assert got["commands"] == 5 and got["only_a_ids"] == [2] and got["only_b_ids"] == [3]
    assert got["mcnemar_p"] == 1.0
    assert paired_comparison(a, frame({1: "C"}, iface="gait")) == {}  # no interface in both runs


def test_prices_from_toml_and_json_and_the_cost(tmp_path):
    toml = tmp_path / "prices.toml"
    toml.write_text('[m1]\ninput = 2.0\noutput = 10.0\n')
    js = tmp_path / "prices.json"
    js.write_text(json.dumps({"models": {"m1": {"input": 2.0, "output": 10.0}}}))
    assert load_prices(toml) == load_prices(js) == {"m1": {"input": 2.0, "output": 10.0}}
    df = pd.concat([frame({1: "CC"}), frame({1: "C"}, model="m2")])
    got = costs(df, load_prices(toml))
    assert got["usd"] == pytest.approx(2 * (100 * 2.0 + 10 * 10.0) / 1e6)  # m2 is not priced, so not costed
    assert got["unpriced_models"] == ["m2"]


@pytest.mark.parametrize("body,word", [("[m1]\ninput = 2.0\n", "needs numbers"), ("not toml [", "not valid TOML"),
                                       ("[m1]\ninput = -1\noutput = 1\n", "negative")])
def test_bad_price_files_say_what_is_wrong(tmp_path, body, word):
    p = tmp_path / "prices.toml"
    p.write_text(body)
    with pytest.raises(ValueError, match=word):
        load_prices(p)


def test_report_of_two_runs_shows_the_paired_test_and_the_cost(tmp_path, capsys):
    from saytap_eval.cli.main import main

    a, b = tmp_path / "a", tmp_path / "b"
    for out, ifaces in ((a, "ours"), (b, "ours,gait")):
        assert main(["run", "--interface", ifaces, "--commands", "1,10", "--no-sim", "--no-report", "--quiet",
                     "--out", str(out)]) == 0
    prices = tmp_path / "prices.toml"
    prices.write_text('["qwen2.5-coder-1.5b-instruct-q4_k_m"]\ninput = 1.0\noutput = 2.0\n')
    capsys.readouterr()
    assert main(["report", str(a), str(b), "--out", str(tmp_path / "rep"), "--prices", str(prices)]) == 0
    out = capsys.readouterr().out
    assert "McNemar" in out and "ours" in out and "gait" not in out.split("McNemar")[1]  # only ours is in both
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "Paired comparison by command" in page and "pass^k" in page and "(not given)" not in page
    bad = tmp_path / "bad.toml"
    bad.write_text("[m]\ninput = 1\n")
    assert main(["report", str(a), "--out", str(tmp_path / "rep2"), "--prices", str(bad)]) == 2
