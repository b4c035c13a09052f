"""Every reader over arbitrary bytes and JSON (issue 23 item 7): a value or the reader's own one-line
error (exit 2 or 3), never another exception."""

import json

from hypothesis import given
from hypothesis import strategies as st

from fuzz.strategies import FUZZ, json_values
from saytap_eval.errors import ToolError, UsageError
from saytap_eval.harness.recordings import read_answers, read_manifest
from saytap_eval.runs.folder import read_config, read_summary, read_trials
from saytap_eval.runs.outputs import read_baseline
from saytap_eval.runs.prices import load_prices

RECORD = {"interface": "ours", "command": 1, "trial": 0, "status": "ok"}
contents = st.one_of(st.binary(max_size=300), json_values.map(lambda v: json.dumps(v).encode()),
                     json_values.map(lambda v: json.dumps(v, ensure_ascii=False).encode("utf-8", "surrogatepass")),
                     st.integers(1, 3000).map(lambda n: b"[" * n + b"]" * n))
record_lines = st.one_of(contents, st.dictionaries(st.sampled_from(
    ["raw_text", "usage", "sim", "verdict", "template", "latency_s", "replayed", "extra", "schema_version", "status",
     "command", "parsed"]), json_values, max_size=4).map(lambda d: json.dumps({**RECORD, **d}).encode()))


def _expect(fn, *errors):
    try:
        fn()
    except errors as exc:
        assert str(exc) and "\n" not in str(exc).split(";")[0]
    except RecursionError as exc:  # pragma: no cover - the point of the suite
        raise AssertionError("a reader recursed without limit") from exc


@given(data=contents)
@FUZZ
def test_config_and_summary(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("run")
    (d / "config.json").write_bytes(data)
    (d / "summary.json").write_bytes(data)
    _expect(lambda: read_config(d), UsageError)
    _expect(lambda: read_summary(d), UsageError)


@given(lines=st.lists(record_lines, max_size=4))
@FUZZ
def test_responses(tmp_path_factory, lines):
    d = tmp_path_factory.mktemp("run")
    (d / "responses.jsonl").write_bytes(b"\n".join(x.replace(b"\n", b" ") for x in lines) + b"\n")
    _expect(lambda: [r.to_dict() for r in read_trials(d)], UsageError)


@given(data=contents, answers=st.lists(contents, max_size=3))
@FUZZ
def test_recording_manifest_and_answers(tmp_path_factory, data, answers):
    d = tmp_path_factory.mktemp("set")
    (d / "manifest.json").write_bytes(data)
    (d / "answers.jsonl").write_bytes(b"\n".join(a.replace(b"\n", b" ") for a in answers) + b"\n")
    _expect(lambda: read_manifest(d), ToolError)
    _expect(lambda: read_answers(d), ToolError)


@given(data=contents)
@FUZZ
def test_baseline_and_prices(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("files")
    (d / "b.json").write_bytes(data)
    (d / "p.json").write_bytes(data)
    (d / "p.toml").write_bytes(data)
    _expect(lambda: read_baseline(d / "b.json"), UsageError)
    _expect(lambda: load_prices(d / "p.json"), ValueError)
    _expect(lambda: load_prices(d / "p.toml"), ValueError)
