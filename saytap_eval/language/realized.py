"""What the robot actually did, as a template the command's own checker can judge (end to end).

The paper judged its five vague commands by watching the robot (Sec. 4.2, Table 2: "jumping up
and down", "struggling to walk, with its RL leg hardly moving", ...). Here every executed trial is
judged automatically: its realized contacts and velocity are turned back into a template and the
command's checker (the one that judged the model's template, ``checkers/``) is applied to it.

Rules (pure functions of numpy arrays; nothing here touches the simulator):

- **Settling.** The first second (``SETTLE_S``, 50 control steps) is left out, as for the mean
  velocity in ``saytap_eval/sim/rollout.py``: the robot starts from a stand.
- **Phase alignment.** The closed loop advances the template's phase before it reads the desired
  contact (``A1Env.step``: ``phase += 1``, then ``pattern[:, phase % T]``, from phase 0 at reset), so
  the desired contact at control step k (0-based) is template column ``(k + 1) % T``
  (``PHASE_OFFSET`` = 1). Realized step k is folded onto that same column, so a robot that follows
  the template exactly gives back the template itself, column for column (tested against the
  environment's own alignment).
- **Folding.** Per template column, the realized contact is the majority over every realized step
  that falls on that column after the first second (whole and partial cycles alike). A tie (an
  even number of cycles split half and half) counts as contact (1): a foot that stood at that
  phase in half of its cycles did not reliably lift there, so a foot that never lifts cannot be
  mistaken for a stepping one.
- **Tolerance (judge v3, issue 21).** The realized template is judged by the same checkers, so by the
  same event rules with the same tolerance: touchdowns and lift-offs within tau = ``TAU_S`` = 40 ms
  (saytap_eval/language/constants.py) count as together, phases shorter than 40 ms are flickers.
  The motion is folded onto T (above) rather than judged from its raw events, for three reasons:
  the controller is driven by the template's own phase, so every realized cycle has the template's
  period and folding compares like with like, column for column; the per-column majority over the
  ~20-40 settled cycles of a 10 s rollout removes single-cycle stumbles, where raw events would need
  a second, cycle-segmenting implementation of every rule and a rule for cycles that disagree; and a
  perfectly followed template folds back to itself, so a template and its perfect realization get
  the same verdict by construction (tested). What v2 lacked was the tolerance: a fold that lands a
  foot one or two steps late (20-40 ms) now passes as the template does, where v2 failed it on a
  share of the columns.
- **Coverage.** Every column needs at least one realized step after the first second, i.e. the
  settled part of the rollout must last at least T steps; a shorter rollout has no realized
  template (reason given).
- **Falls.** A rollout that fell (or went numerically unstable) has no realized template: the
  command was not carried out, whatever the robot did before.
- **Velocity.** The realized velocity is the mean forward (base-frame x) velocity after the first
  second, snapped to the nearest value of the velocity set (-1, -0.5, 0, 0.5, 1 m/s, Sec. 3.1) when
  it lies within ``VELOCITY_TOLERANCE`` (0.125 m/s) of it; otherwise there is no valid velocity.
  Issue 13 wrote "within 0.25 m/s" and also asked that 0.80 m/s give no valid velocity; with the set
  0.5 m/s apart, 0.25 would snap every speed up to 1.25 m/s (0.80 to 1.0), so the tolerance is a
  quarter of the spacing, which satisfies both of the issue's examples (0.62 -> 0.5, 0.80 -> none).
- **Verdict.** The command's checker judges the realized template at the snapped velocity. With no
  valid velocity the checker is given the raw mean velocity: a checker that asks for an exact set
  value then fails with its own reason, while one that asks only for a direction (27 back off,
  30 chase) or for none (26 picnic) judges the motion alone. A trial with no realized template
  (fell, too short, not executed) is ``incorrect`` with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from saytap_eval.language.checkers import run_checker
from saytap_eval.language.checkers._rows import together
from saytap_eval.language.checkers.base import INCORRECT, Verdict
from saytap_eval.language.checkers.gaits import GAIT_RULES, gait_reason
from saytap_eval.language.commands import Command, get_command
from saytap_eval.language.constants import CONTROL_HZ, SAYTAP_FOOT_ORDER, VELOCITIES
from saytap_eval.language.template import Template

SETTLE_S = 1.0
"""Seconds left out at the start (the same settling time as the closed loop's mean velocity)."""
PHASE_OFFSET = 1
"""Realized step k (0-based) lies on template column (k + PHASE_OFFSET) % T (see the module docstring)."""
VELOCITY_TOLERANCE = 0.125
"""A mean velocity snaps to a set value within this many m/s of it (a quarter of the set's spacing)."""
BARELY = 0.1
"""A foot barely moved when it spent less than this share of the cycle in its rarer state."""


def settle_steps(settle_s: float = SETTLE_S) -> int:
    return int(round(settle_s * CONTROL_HZ))


def phases(n_steps: int, T: int, offset: int = PHASE_OFFSET) -> np.ndarray:
    """Template column of each control step 0..n_steps-1."""
    return (np.arange(n_steps) + offset) % T


def fold(contacts: np.ndarray, T: int, start: int | None = None, offset: int = PHASE_OFFSET) -> np.ndarray | None:
    """Fold realized contacts (4, n) onto a period-T template by per-column majority.

    Args:
        contacts: realized contacts, SayTap foot order, one column per control step from step 0.
        T: the desired template's period.
        start: first step used (default: the end of the first second).
        offset: phase alignment, see ``PHASE_OFFSET``.

    Returns:
        The (4, T) uint8 realized pattern (ties count as contact), or None when some column has
        no realized step after ``start``.
    """
    contacts = np.asarray(contacts)
    assert contacts.ndim == 2 and contacts.shape[0] == 4, f"expected (4, n) contacts, got {contacts.shape}"
    start = settle_steps() if start is None else start
    cols = phases(contacts.shape[1], T, offset)[start:]
    tail = contacts[:, start:].astype(np.int64)
    count = np.bincount(cols, minlength=T)
    if tail.shape[1] == 0 or (count == 0).any():
        return None
    ones = np.stack([np.bincount(cols, weights=tail[f], minlength=T) for f in range(4)])
    return (2 * ones >= count[None, :]).astype(np.uint8)


def mean_velocity(vx: np.ndarray, start: int | None = None) -> float | None:
    """Mean forward velocity after ``start`` (default: the first second); None without finite samples."""
    start = settle_steps() if start is None else start
    tail = np.asarray(vx, dtype=float)[start:]
    tail = tail[np.isfinite(tail)]
    return float(tail.mean()) if tail.size else None


def snap_velocity(v: float | None, tolerance: float = VELOCITY_TOLERANCE,
                  velocities: tuple[float, ...] = VELOCITIES) -> float | None:
    """The nearest value of the velocity set if ``v`` lies within ``tolerance`` of it, else None."""
    if v is None or not np.isfinite(v):
        return None
    nearest = min(velocities, key=lambda s: abs(s - v))
    return float(nearest) if abs(nearest - v) <= tolerance + 1e-9 else None


@dataclass(frozen=True)
class Realized:
    """The realized template of one rollout.

    Attributes:
        template: the folded pattern with the velocity the checker sees (the snapped velocity, or
            the raw mean when none is valid); None when there is no realized template.
        velocity: the snapped velocity, None when the mean is not near any value of the set.
        mean_vx: the mean forward velocity after the first second (m/s), None without samples.
        missing: why there is no realized template (None when there is one).
    """

    template: Template | None
    velocity: float | None
    mean_vx: float | None
    missing: str | None = None

    @property
    def rows(self) -> list[str] | None:
        return self.template.rows() if self.template is not None else None


def realize(contacts: np.ndarray, vx: np.ndarray, T: int, fell: bool, fall_step: int | None = None,
            start: int | None = None) -> Realized:
    """The realized template of a rollout (rules in the module docstring).

    Args:
        contacts: realized contacts (4, n), SayTap order, steps 0..n-1 of the rollout (up to a fall).
        vx: forward velocity per step (n,).
        T: the desired template's period.
        fell: whether the rollout fell or went unstable.
        fall_step: the step of the fall, for the reason (default: the rollout's length).
    """
    start = settle_steps() if start is None else start
    contacts = np.asarray(contacts)
    n = contacts.shape[1]
    mean = mean_velocity(vx, start)
    if fell:
        at = n if fall_step is None else fall_step
        return Realized(None, None, mean, f"the robot fell after {at / CONTROL_HZ:.2f} s: no realized motion to judge")
    pattern = fold(contacts, T, start)
    if pattern is None:
        return Realized(None, None, mean, f"the rollout has {max(0, n - start)} steps after the first second, "
                        f"fewer than the template's period T = {T}: no realized template")
    snapped = snap_velocity(mean)
    # the checker's reason quotes the velocity it saw: a raw mean is shown to the centimetre per second
    shown = snapped if snapped is not None else (round(mean, 2) if mean is not None else 0.0)
    return Realized(Template(pattern, shown), snapped, mean)


def judge(command: Command, realized: Realized) -> Verdict:
    """The command's own checker applied to the realized template and velocity."""
    if realized.template is None:
        return Verdict(INCORRECT, realized.missing or "no realized template")
    verdict = run_checker(command.checker, realized.template, command.params)
    if realized.velocity is None and realized.mean_vx is not None:
        near = ", ".join(f"{v:g}" for v in VELOCITIES)
        return Verdict(verdict.verdict, f"{verdict.reason} (realized mean velocity {realized.mean_vx:.2f} m/s is not within "
                                        f"{VELOCITY_TOLERANCE:g} m/s of any of {near})")
    return verdict


def realized_record(command: Command, realized: Realized) -> dict:
    """The fields stored per trial beside the template verdict."""
    v = judge(command, realized)
    return {"realized_verdict": v.verdict, "realized_reason": v.reason, "realized_template": realized.rows,
            "realized_velocity": realized.velocity,
            "realized_mean_vx": None if realized.mean_vx is None else round(realized.mean_vx, 4)}


# -- describing a realized motion in words (the report's extended-command table) ------------------

def gait_family(t: Template) -> str:
    """A name for a realized pattern: stand, three-legged stand, trot, pace, bound, pronk, near-gait or irregular.

    A gait passes the gait checker's own rules (``checkers/gaits.py``); a pronk has all four feet
    stepping together, within tau (``checkers/_rows.py``; as a name, at any frequency); a pattern
    that does neither is named after the gait whose two pairs agree at the most columns
    (``near-trot, pairs in phase 85%``; a description, not a rule).
    """

    p = t.pattern
    moving = [f for j, f in enumerate(SAYTAP_FOOT_ORDER) if p[j].min() != p[j].max()]
    if not moving:
        up = [f for j, f in enumerate(SAYTAP_FOOT_ORDER) if p[j].max() == 0]
        return "stand" if not up else f"stand with {', '.join(up)} in the air"
    for gait in ("TROT", "PACE", "BOUND"):
        if gait_reason(t, gait) is None:
            return gait.lower()
    if len(moving) == 4 and all(together(t, "FL", f, "") is None for f in SAYTAP_FOOT_ORDER[1:]):
        return "pronk (all feet together)"
    idx = SAYTAP_FOOT_ORDER.index
    paired = {g: min(float((p[idx(a)] == p[idx(b)]).mean()) for a, b in GAIT_RULES[g][:2]) for g in ("TROT", "PACE", "BOUND")}
    best = max(paired, key=paired.get)
    if paired[best] >= 0.75:
        return f"near-{best.lower()} (pairs in phase {paired[best]:.0%}, {len(moving)} feet step)"
    return f"irregular stepping ({len(moving)} feet step)"


def describe(realized: Realized) -> str:
    """One line on what the robot did: gait family, direction and speed, a foot that barely moved."""
    if realized.template is None:
        return realized.missing or "no realized motion"
    t = realized.template
    v = realized.mean_vx or 0.0
    speed = {0.5: "slowly", 1.0: "fast"}.get(abs(realized.velocity) if realized.velocity is not None else -1.0,
                                             "at no set speed")
    where = "in place" if realized.velocity == 0.0 else f"{'forward' if v > 0 else 'backward'} {speed}"
    parts = [f"{gait_family(t)}, {where} ({v:+.2f} m/s)",
             "on the ground " + ", ".join(f"{f} {t.pattern[j].mean():.0%}" for j, f in enumerate(SAYTAP_FOOT_ORDER))]
    stepping = any(row.min() != row.max() for row in t.pattern)  # in a stand every foot is still by design
    for j, f in enumerate(SAYTAP_FOOT_ORDER):
        ground = float(t.pattern[j].mean())
        if stepping and min(ground, 1 - ground) < BARELY:
            parts.append(f"{f} barely moved ({'on the ground' if ground >= 0.5 else 'in the air'} "
                         f"{max(ground, 1 - ground):.0%} of the cycle)")
    return "; ".join(parts)


def realized_fields(command_id: int, contacts: np.ndarray, vx: np.ndarray, T: int, fell: bool,
                    fall_step: int | None = None, declined: str | None = None) -> dict:
    """The stored realized fields of one rollout of command ``command_id`` (the closed loop's hook).

    ``declined`` (the cell a controller's envelope stood on instead of walking the template; None:
    it walked it): such a trial is never realized, neither correct nor a fall. Its stand is still
    judged, and shown in the reason, but not counted: a stand would pass a command to stand still,
    and a controller's refusal must not turn a wrong answer into a realized one.
    """
    rec = realized_record(get_command(command_id), realize(contacts, vx, T, fell, fall_step))
    if declined:
        rec["realized_verdict"] = INCORRECT
        rec["realized_reason"] = (f"declined ({declined}): the controller stood instead, not counted as realized; "
                                  f"the stand: {rec['realized_reason']}")
    return rec


def describe_fields(sim: dict | None) -> str:
    """``describe`` for a stored trial: its closed-loop result with the realized fields, None if not executed."""
    if not sim:
        return "not executed (the answer gave no template)"
    rows = sim.get("realized_template")
    if not rows:
        return sim.get("realized_reason") or "no realized motion"
    rows = rows.split() if isinstance(rows, str) else rows
    mean, snapped = sim.get("realized_mean_vx"), sim.get("realized_velocity")
    shown = snapped if snapped is not None else (round(mean, 2) if mean is not None else 0.0)
    return describe(Realized(Template.from_rows(rows, shown), snapped, mean))
