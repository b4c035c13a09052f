"""The command line's option space (issue 23 item 7): any mix of options ends in 0-3 with one line,
never exit 4, never a traceback."""

from hypothesis import given
from hypothesis import strategies as st

from fuzz.strategies import FEW, texts
from saytap_eval.cli.main import main

weird = st.one_of(texts, st.sampled_from(["0", "-1", "1e309", "nan", "inf", "1e8", "99999999999999999999", "",
                                          "1-100000000", "5-1", "1,1", "all", "basic", "../..", "/dev/null",
                                          "replay/..", "replay/../x", "replay/x", "-"]))
# (no openai/ or local/ models: those would sample live; their option checks are drawn all the same)
OPTIONS = ["--interface", "--commands", "--trials", "--temperature", "--max-tokens", "--concurrency", "--model",
           "--timeout", "--base-url", "--api-key-env", "--baseline", "--write-baseline", "--sim-seconds", "--dynamics",
           "--answer-format"]


@given(opts=st.lists(st.tuples(st.sampled_from(OPTIONS), weird), max_size=3))
@FEW
def test_run_options(tmp_path_factory, capsys, no_network, opts):
    out = tmp_path_factory.mktemp("o") / "r"
    argv = ["run", "--no-sim", "--no-report", "--quiet", "--commands", "1", "--trials", "1", "--out", str(out)]
    for flag, value in opts:
        argv += [flag, value]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, 1, 2, 3), err
    assert "Traceback" not in err and "internal error" not in err


@given(sub=st.sampled_from(["check", "prompt"]), command=weird, interface=st.sampled_from(["ours", "gait", "phase"]),
       body=st.binary(max_size=200))
@FEW
def test_check_and_prompt(tmp_path_factory, capsys, sub, command, interface, body):
    f = tmp_path_factory.mktemp("c") / "answer.txt"
    f.write_bytes(body)
    argv = [sub, "--interface", interface, "--command", command] + ([str(f)] if sub == "check" else [])
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, 1, 2), err
    assert "Traceback" not in err
