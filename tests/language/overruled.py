"""Hand-written fixtures whose expert verdict judge v3 does not give, each with why (issue 21).

The fixtures in tests/handwritten stay as the expert wrote them. Where a rule change makes the
checker disagree with one, the test that uses it is marked ``xfail(strict=True)`` with the reason
below, so the disagreement shows in every test run (and an xfail that starts passing fails the run);
docs/judge-v3-moves.md says why the rule, not the fixture, is kept.
"""

OVERRULED = {
    21: ("CORRECT_OURS[21]'s suspension phase is one 20 ms all-zero column (step 8); judge v3 counts a "
         "suspension, like every other phase, only from 2 steps (40 ms) on, as issue 21 asks. The new "
         "fixture TROT_SUSPENSION_40MS is the corrected answer."),
}
