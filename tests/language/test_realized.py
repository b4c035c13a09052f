"""The realized template: folding, velocity snapping, falls, and the command's own checker on the motion."""

import re

import numpy as np
import pytest

from handwritten.answers import CORRECT_OURS, TROT
from language.overruled import OVERRULED
from saytap_eval.language.checkers import run_checker
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.realized import (
    PHASE_OFFSET,
    Realized,
    describe,
    fold,
    judge,
    realize,
    realized_record,
    settle_steps,
    snap_velocity,
)
from saytap_eval.language.template import Template

STEPS = 500  # 10 s at 50 Hz, the closed loop's default


def follow(pattern: np.ndarray, steps: int = STEPS) -> np.ndarray:
    """Contacts of a robot that realizes ``pattern`` exactly, with the closed loop's phase alignment."""
    T = pattern.shape[1]
    return pattern[:, (np.arange(steps) + PHASE_OFFSET) % T]


def perfect(t: Template) -> Realized:
    return realize(follow(t.pattern), np.full(STEPS, t.velocity), t.T, fell=False)


def templates():
    """Every hand-written correct SayTap answer, as a template (read here, so no interface is involved)."""
    out = {}
    for cid, text in CORRECT_OURS.items():
        velocity = float(re.search(r"Output: (\S+)", text).group(1))
        rows = [re.search(rf"{f}: ([01]+)", text).group(1) for f in ("FL", "FR", "RL", "RR")]
        out[cid] = Template.from_rows(rows, velocity)
    return out


def test_a_perfectly_realized_template_gets_its_templates_verdict_for_every_command():
    # every answer against every command: correct and incorrect verdicts alike carry over, reason and all
    answers = templates()
    verdicts = set()
    for c in all_commands():
        for cid, t in answers.items():
            r = perfect(t)
            assert r.template == t
            template_verdict = run_checker(c.checker, t, c.params)  # what evaluate() gives the template
            assert judge(c, r) == template_verdict, (c.id, cid)
            verdicts.add(template_verdict.verdict)
    assert verdicts == {"correct", "incorrect"}


@pytest.mark.parametrize("cid", [pytest.param(c, marks=pytest.mark.xfail(strict=True, reason=OVERRULED[c]))
                                 if c in OVERRULED else c for c in sorted(CORRECT_OURS)])
def test_every_correct_answer_realized_perfectly_is_correct(cid):
    v = judge(get_command(cid), perfect(templates()[cid]))
    assert v.verdict == "correct", (cid, v.reason)


def test_a_declined_stand_is_never_realized_even_where_the_command_asks_to_stand():
    """A controller that stood by its envelope instead of walking an answer to "stand still" did what
    the command asks, but not what the answer said: not realized, its stand still in the reason."""
    from saytap_eval.language.realized import realized_fields

    stand = templates()[1]  # command 1's correct answer stands in place
    args = (1, follow(stand.pattern), np.zeros(STEPS), stand.T, False)
    assert realized_fields(*args)["realized_verdict"] == "correct"
    got = realized_fields(*args, declined="1 m/s, flight, pronk")
    assert got["realized_verdict"] == "incorrect"
    assert got["realized_reason"].startswith("declined (1 m/s, flight, pronk): the controller stood instead, not "
                                             "counted as realized; the stand: ")
    assert got["realized_reason"].endswith(realized_fields(*args)["realized_reason"])


def test_a_realized_trot_with_a_foot_that_never_lifts_fails_trot_forward_slowly():
    t = Template.from_rows(TROT, 0.5)
    for foot in range(4):
        contacts = follow(t.pattern).copy()
        contacts[foot] = 1  # this foot stays on the ground the whole time
        v = judge(get_command(10), realize(contacts, np.full(STEPS, 0.5), t.T, fell=False))
        assert v.verdict == "incorrect"
        assert "never lifts" in v.reason and ("FL", "FR", "RL", "RR")[foot] in v.reason


def test_a_fall_fails_every_command_even_with_perfect_contacts_before_it():
    for cid, t in templates().items():
        r = realize(follow(t.pattern, 120), np.full(120, t.velocity), t.T, fell=True)
        assert r.template is None and r.rows is None
        v = judge(get_command(cid), r)
        assert v.verdict == "incorrect" and "fell after 2.40 s" in v.reason
        rec = realized_record(get_command(cid), r)
        assert rec["realized_verdict"] == "incorrect" and rec["realized_template"] is None


@pytest.mark.parametrize("v, snapped", [(0.62, 0.5), (0.80, None), (-0.62, -0.5), (-0.80, None), (0.05, 0.0),
                                        (-0.1, 0.0), (0.2, None), (0.9, 1.0), (1.1, 1.0), (1.3, None),
                                        (0.375, 0.5), (float("nan"), None), (None, None)])
def test_velocity_snaps_to_the_set_within_the_tolerance(v, snapped):
    assert snap_velocity(v) == snapped


def test_the_mean_velocity_leaves_out_the_first_second():
    t = Template.from_rows(TROT, 0.5)
    vx = np.full(STEPS, 0.62)
    vx[: settle_steps()] = -3.0  # the start-up transient must not count
    r = realize(follow(t.pattern), vx, t.T, fell=False)
    assert r.velocity == 0.5 and r.mean_vx == pytest.approx(0.62)
    assert judge(get_command(10), r).verdict == "correct"


def test_no_valid_velocity_fails_a_speed_command_but_not_a_direction_only_one():
    bound = templates()[30].pattern
    r = realize(follow(bound), np.full(STEPS, 0.80), bound.shape[1], fell=False)
    assert r.velocity is None
    fast = judge(get_command(12), r)  # "Bound forward fast" asks for exactly 1.0
    assert fast.verdict == "incorrect" and "0.80 m/s is not within" in fast.reason
    assert judge(get_command(30), r).verdict == "correct"  # "Go catch that squirrel": a bound forward, any speed
    assert judge(get_command(26), r).verdict == "correct"  # picnic: any bound


def test_folding_recovers_a_known_pattern_from_a_noisy_sequence():
    t = Template.from_rows(TROT, 0.5)
    rng = np.random.default_rng(7)
    contacts = follow(t.pattern).copy()
    flips = rng.random(contacts.shape) < 0.15  # 15% of the steps misread, independently
    contacts[flips] ^= 1
    contacts[:, : settle_steps()] = 0  # whatever happened in the first second is left out
    assert (contacts != follow(t.pattern)).any()
    assert (fold(contacts, t.T) == t.pattern).all()


def test_folding_by_hand_majority_tie_and_alignment():
    # T = 4, start 0, offset 1: step k lies on column (k + 1) % 4, so steps 0..7 visit columns 1,2,3,0,1,2,3,0
    seq = np.array([[1, 1, 0, 0, 1, 0, 0, 0],    # col1: 1,1 tie->1; col2: 1,0 tie->1; col3: 0,0; col0: 0,0
                    [0, 0, 0, 1, 0, 0, 0, 1],    # col0: 1,1
                    [1, 1, 1, 1, 1, 1, 1, 1],
                    [0, 0, 0, 0, 0, 0, 0, 0]], dtype=np.uint8)
    assert fold(seq, 4, start=0).tolist() == [[0, 1, 1, 0], [1, 0, 0, 0], [1, 1, 1, 1], [0, 0, 0, 0]]
    # three cycles: a majority of two to one wins
    seq3 = np.array([[1, 0, 1, 0, 1, 1, 0, 0, 0, 1, 0, 0]] * 4, dtype=np.uint8)
    # columns 1,2,3,0 repeated: col1 <- 1,1,0 ; col2 <- 0,1,1 ; col3 <- 1,0,0 ; col0 <- 0,0,0
    assert fold(seq3, 4, start=0)[0].tolist() == [0, 1, 1, 0]


def test_folding_a_shifted_robot_gives_the_shifted_pattern():
    t = Template.from_rows(TROT, 0.5)
    late = np.roll(follow(t.pattern), 3, axis=1)  # the robot lags the template by three steps
    assert (fold(late, t.T) == np.roll(t.pattern, 3, axis=1)).all()


def test_too_short_a_rollout_has_no_realized_template():
    t = Template.from_rows(TROT, 0.5)
    r = realize(follow(t.pattern, settle_steps() + 20), np.full(settle_steps() + 20, 0.5), t.T, fell=False)
    assert r.template is None and "fewer than the template's period T = 26" in judge(get_command(10), r).reason


def test_the_closed_loop_desired_series_folds_back_onto_its_template():
    # The alignment the module documents, checked against the environment itself (needs mujoco).
    # The shipped controller keeps the robots up (a robot that falls is reset, restarting its phase).
    pytest.importorskip("mujoco")
    from saytap_eval.paths import policy_dir
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import simulate

    if not (policy_dir() / "default.toml").exists():
        pytest.skip("no shipped controller in policy/")
    ts = [Template.from_rows(TROT, 0.5), templates()[25], templates()[29]]
    results = simulate(ts, MLPPolicy(), seconds=3.0)  # the settled 2 s cover every T here
    assert not any(r.fell for r in results)
    for t, res in zip(ts, results):
        assert (fold(res.desired, t.T, start=0) == t.pattern).all()
        assert (fold(res.desired, t.T) == t.pattern).all()


def test_descriptions_name_gait_direction_speed_and_a_still_foot():
    answers = templates()
    assert describe(perfect(answers[10])).startswith("trot, forward slowly (+0.50 m/s)")
    assert describe(perfect(answers[20])).startswith("pace, backward fast (-1.00 m/s)")
    assert describe(perfect(answers[6])).startswith("bound, in place")
    assert describe(perfect(answers[1])).startswith("stand, in place")
    assert describe(perfect(answers[2])).startswith("stand with FL in the air")
    limp = answers[29].pattern
    r = realize(follow(limp), np.full(STEPS, 0.3), limp.shape[1], fell=False)
    text = describe(r)
    assert "forward at no set speed (+0.30 m/s)" in text and "RL barely moved (in the air 92% of the cycle)" in text
    assert describe(realize(follow(limp, 90), np.zeros(90), limp.shape[1], fell=True)).startswith("the robot fell")


def _record(cid, trial, verdict, sim, rows=TROT, velocity=0.5):
    """A stored trial; one that was executed carries its template (``rows``, ``velocity``)."""
    rec = {"interface": "ours", "command": cid, "trial": trial, "status": "ok", "verdict": verdict, "sim": sim}
    return dict(rec, template=list(rows), velocity=velocity) if sim is not None else rec


def _sim(cid, t, contacts, vx, fell=False):
    from saytap_eval.language.realized import realized_fields

    base = {"status": "fell" if fell else "ok", "fell": fell, "contact_agreement": 1.0,
            "contact_agreement_per_foot": {f: 1.0 for f in ("FL", "FR", "RL", "RR")}, "mean_vx": float(np.mean(vx)),
            "vx_error": 0.0}
    return dict(base, **realized_fields(cid, contacts, vx, t.T, fell, contacts.shape[1]))


def test_realized_accuracy_counts_unparsed_and_fallen_trials_as_failures():
    from saytap_eval.runs.summary import scores_frame, summarize

    t = Template.from_rows(TROT, 0.5)
    walked = _sim(10, t, follow(t.pattern), np.full(STEPS, 0.5))
    stiff = follow(t.pattern).copy()
    stiff[0] = 1
    records = [_record(10, 0, "correct", walked),                                         # passes
               _record(10, 1, "correct", _sim(10, t, stiff, np.full(STEPS, 0.5))),       # FL never lifts
               _record(10, 2, "correct", _sim(10, t, follow(t.pattern, 80), np.full(80, 0.5), fell=True)),
               _record(10, 3, "noanswer", None),                                          # no template, not executed
               _record(1, 0, "incorrect", _sim(1, t, np.ones((4, STEPS), np.uint8), np.zeros(STEPS)),
                       velocity=0.0)]  # stood still
    s = summarize(scores_frame(records))["interfaces"]["ours"]
    assert s["per_command"]["10"]["realized_accuracy"] == 0.25 and s["per_command"]["10"]["accuracy"] == 0.75
    assert s["per_command"]["1"]["realized_accuracy"] == 1.0  # a wrong template the robot still carried out right
    assert s["basic"]["realized_accuracy"] == 0.4 and s["basic"]["accuracy"] == 0.6
    # worked by hand: clusters are commands; residuals sum to 0.6 - 3 * 0.4 = -0.6 (command 10) and 0.6 (1),
    # se = sqrt(2 / 1 * 0.72) / 5 = 0.24, so 0.4 -+ 1.96 * 0.24 = [-0.0704 -> 0, 0.8704]
    assert s["basic"]["realized_ci95"] == [0.0, pytest.approx(0.8704, abs=1e-4)]
    # per distinct (command, velocity, template): command 10's three executed trials share one template
    # (1 of 3 realized), its noanswer is one more unit (0), command 1's template one (1): (1/3 + 0 + 1) / 3
    assert s["basic"]["distinct_templates"] == 3
    assert s["basic"]["realized_accuracy_distinct"] == pytest.approx((1 / 3 + 1) / 3, abs=1e-4)


def test_no_closed_loop_means_no_realized_accuracy():
    from saytap_eval.runs.summary import format_table, scores_frame, summarize

    s = summarize(scores_frame([_record(10, 0, "correct", None), _record(10, 1, "incorrect", None)]))
    assert "realized_accuracy" not in s["interfaces"]["ours"]["basic"]
    assert "realized" in format_table(s).splitlines()[0]


def test_gait_family_names_pronks_and_near_gaits():
    from saytap_eval.language.realized import gait_family

    pronk = Template.from_rows(["11110000"] * 4, 0.0)
    assert gait_family(pronk) == "pronk (all feet together)"
    sloppy = np.array([[int(c) for c in r] for r in TROT], dtype=np.uint8)
    sloppy[3, 5:8] = 0  # RR lifts early for 3 of 26 steps: the diagonals agree at 88%, under the trot's 90%
    assert gait_family(Template(sloppy, 0.5)).startswith("near-trot (pairs in phase 88%")
