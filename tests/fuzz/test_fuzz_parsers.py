"""The answer parsers and the sanitizer over arbitrary text (issue 23 item 7)."""

import json

from hypothesis import given
from hypothesis import strategies as st

from fuzz.strategies import CANARY, FUZZ, json_values, texts
from saytap_eval.errors import printable
from saytap_eval.harness.openai_provider import content_text
from saytap_eval.harness.redact import sanitize, sanitize_answer
from saytap_eval.language.commands import all_commands
from saytap_eval.language.interfaces import names
from saytap_eval.language.judge import evaluate

IDS = [c.id for c in all_commands()]


def _pattern(v, rows):
    return f"Output: {v}\n" + "\n".join(f"{f}: {r}" for f, r in zip("FL FR RL RR".split(), rows))


answers = st.one_of(texts, st.text(max_size=300),
                    st.builds(_pattern, st.floats(allow_nan=True),
                              st.lists(st.text("01 ", max_size=30), min_size=4, max_size=4)),
                    json_values.map(json.dumps))


@given(interface=st.sampled_from(names()), command=st.sampled_from(IDS), text=answers, seed=st.integers(0, 2**31))
@FUZZ
def test_every_parser_gives_a_verdict(interface, command, text, seed):
    from saytap_eval.language.commands import get_command

    ev = evaluate(interface, get_command(command), text, seed=seed)
    assert ev.verdict in ("correct", "incorrect", "noanswer")


@given(value=json_values)
@FUZZ
def test_sanitize_leaves_no_key_and_only_storable_text(value):
    out = sanitize(value, [CANARY])
    blob = json.dumps(out, ensure_ascii=False)
    blob.encode("utf-8")
    assert CANARY not in blob


@given(text=texts)
@FUZZ
def test_answers_and_printed_text_are_clean(text):
    a = sanitize_answer(text, [CANARY])
    a.encode("utf-8")
    assert CANARY not in a
    shown = printable(text)
    assert not any(ord(c) < 32 and c not in "\n\t" or 0x7f <= ord(c) <= 0x9f for c in shown)


@given(content=json_values)
@FUZZ
def test_content_text_is_total(content):
    text, reason = content_text(content)
    assert isinstance(text, str) and (reason is None or isinstance(reason, str))
