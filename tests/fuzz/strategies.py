"""Hypothesis strategies for the fuzz suite: JSON values with the hostile characters servers and files send."""

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

CANARY = "sk-canary-fuzz-1234567890ab"

# Each test is sized so the whole suite stays well within a minute of CPU (CI runs it on every push);
# derandomized, so CI draws the same cases every time; no example database is written into the checkout.
FUZZ = settings(max_examples=200, deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow,
                                                                                      HealthCheck.function_scoped_fixture])
FEW = settings(FUZZ, max_examples=40)

hostile_chars = st.sampled_from(["\ud800", "\udfff", "\x1b[2J", "\x1b]0;t\x07", "\x9b", "\x00", "\u202e", "\ufeff",
                                 f"Bearer {CANARY}", CANARY, "Authorization: ", "\n", "é", "🦿"])
texts = st.lists(st.one_of(st.text(max_size=12), hostile_chars), max_size=6).map("".join)
scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**12), st.floats(allow_nan=True), texts)
json_values = st.recursive(scalars, lambda kids: st.one_of(st.lists(kids, max_size=4),
                                                           st.dictionaries(texts, kids, max_size=4)), max_leaves=12)
