"""``MPCParams``: every tunable of the controller, with the reason each rule exists."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from saytap_eval.sim.a1 import SUBSTEPS
from saytap_eval.sim.controllers.mpc import srb, swing

HOLD_POSITIONS = ("always", "never", "standing")
"""``MPCParams.hold_position``'s values (see there)."""


@dataclass
class MPCParams:
    """Controller parameters (see srb.SRBParams and swing.SwingParams for the parts).

    Attributes:
        com_height: com height reference (m); the trunk is about 2 cm above the com.
        max_lead: the xy position reference stays within this distance of the com (m).
        ramp_s: the commanded velocity ramps up over this time (s).
        support_shift: share of the cycle-mean support centroid the com reference is moved to.
        mpc_every: physics steps between MPC solves (4 = once per control step).
        narrow: footholds move this share of the way from the nominal stance toward the body
            centre, per leg, by the mean centroid of the legs it shares stance with (a pace's
            lateral pair or a bound's front pair then stands nearer the com line; a trot's
            diagonal pair, centred already, is unchanged).
        narrow_long, narrow_ramp: ``narrow`` grows linearly to ``narrow_long`` as the cycle's
            duration goes from narrow_ramp[0] to narrow_ramp[1] s: a long single-pair stance lets
            the com fall away from the pair's line for longer, so the feet must stand nearer to it.
            0.95 since 2026-12-21 (0.85 before: half the falls on the wide bounds; bench/RESULTS.md).
        startup_s: a leg up the whole cycle stays down this long at the start while the com moves
            over the other three feet (lifting it at once leaves the com on the support polygon's
            edge, from where no admissible force moves it inward); costs about 20 cells of 2000.
        flight_raise: templates with flight phases stand up to this much taller (the apex of the
            ballistic flight above the stance height, capped), so the landing dip stays above
            the fall height.
        catch_offset, catch_steps: when the first liftoff leaves feet whose nominal stance is
            further than catch_offset (m) from the com (a bound's front pair: 0.18 m), the lifting
            legs land after at most catch_steps steps and stay down until their scheduled touchdown
            (a few early-contact cells in the first phase instead of a fall). Templates with
            flight phases use catch_steps_flight instead (measured: with 3, every duty-0.4 bound
            of T 20-30 fell; with 6, slippery paces fell at the first lateral stance).
        model_mass: the SRB mass is the model's total (the payload preset included; inertia scaled
            alike) instead of ``srb.mass``: the oracle reads it, as it reads the friction.
        passive_comp: add -qfrc_passive (the model's joint damping, e.g. the damped preset) to
            every leg's torque, so that swing tracking and stance forces are what was planned.
        friction_margin: the pyramid's mu is this share of the model's foot-floor friction when
            ``srb.mu`` is None (the oracle reads the friction: 0.6 nominal, 0.3 slippery).
        hold_position: "always": the xy reference integrates the command from the start (leashed
            by max_lead), so a push is walked back; "never" restarts it at the com every solve
            (velocity tracking only); "standing": only templates with velocity 0 hold it (a
            three-legged stand needs it: without, the com left the support triangle in every
            run). A student cannot observe its position (issue 20), so it cannot copy a walk back
            while moving; the teacher (train/teacher.py) uses "standing".
        max_flight: flight phases (no foot down) longer than this many control steps that land on
            fewer than four feet are cut to it, all four feet down for the rest
            (``schedule.limit_flights``); 0: none are. A bound asking for a longer jump than two
            legs' force limits can catch is walked as a lower one instead of falling (measured on
            the replayed answers' flight templates: 27 falls of 30 with 0, 9 with 8; the wide
            suite has no such flight; docs/controllers.md). 8 (0.16 s) since 2026-12-21.
        hold_heading: the heading reference is the starting yaw; False takes the current yaw at
            every solve (yaw rate damped only), for the same reason: the student sees no yaw.
        flight_legs: in a swing that is mostly flight (``controller.FLIGHT_SWING``: a pronk's, not
            the brief flight inside a trot's or bound's swing) the foot keeps the standing leg
            length below the com instead of following the world-frame swing arc, and a foot that
            touches down while the trunk comes down (or in the flight's second half) stands from
            then on, the MPC giving it forces, instead of waiting for its scheduled stance.
            Without it a short jump lands on folded legs still swinging (the com 0.21 m at the
            fall), and the legs' own swing pitches the airborne body (55-290 deg/s on the
            teacher's pronk falls; the SRB model leaves the legs' inertia out). Off by default
            (2026-12-23; docs/controllers.md: on the card's nominal suites it trades the wide
            pronks' agreement for the paper bounds' falls).
        max_stroke: a template with a swing that is mostly flight (``plan.flight_swings``: a
            pronk's, and the rear pair's of a bound whose long flight ``max_flight`` cuts) tracks at
            most the speed at which its longest stance covers this many metres
            (``plan.stroke_speed``; 0: no cap). At 1 m/s a pronk that
            stands 0.3 s or more on four feet ends each stance with every leg at its full reach
            (0.36 m hip to foot) at the standing height the fall rule leaves (App. C.3), and the
            takeoff has no push left: 11 of the ``flight_legs`` teacher's 21 training pronks at
            1 m/s fell, 6 with 0.22 (docs/controllers.md). Off by default (2026-12-24); the teacher
            takes it by ``--teacher-set``.
        flight_tuck: with ``flight_legs``, a flight swing's leg shortens by up to this much (m) so
            that, on the com's ballistic path (its height and vertical speed now), the foot meets
            the ground at the scheduled landing rather than when the com is back at standing
            height (none for a jump short by ``controller.FLIGHT_SHORT`` or more: it lands early on
            standing legs); 0: the fixed 2 cm tuck at takeoff (``controller.FLIGHT_TUCK``). A pronk
            whose jump comes out lower than planned lands early without it: the ``flight_legs``
            teacher realized 0.8 of the wide suite's T 20 pronk flights (agreement 0.87-0.90, under
            the goal's 0.9), 0.9 with 0.03 (0.93-0.95). Off by default (2026-12-24); the teacher
            takes it by ``--teacher-set``.
    """

    srb: srb.SRBParams = field(default_factory=srb.SRBParams)
    swing: swing.SwingParams = field(default_factory=swing.SwingParams)
    com_height: float = 0.28
    max_lead: float = 0.1
    ramp_s: float = 0.5
    support_shift: float = 1.0
    mpc_every: int = SUBSTEPS
    narrow: float = 0.5
    narrow_long: float = 0.95
    narrow_ramp: tuple = (0.3, 0.5)
    startup_s: float = 0.4
    flight_raise: float = 0.03
    catch_offset: float = 0.1
    model_mass: bool = True
    passive_comp: bool = True
    catch_steps: int = 3
    catch_steps_flight: int = 6
    friction_margin: float = 0.75
    hold_position: str = "always"
    hold_heading: bool = True
    max_flight: int = 8
    flight_legs: bool = False
    max_stroke: float = 0.0
    flight_tuck: float = 0.0

    def __post_init__(self):
        check(self)


def check(params: MPCParams) -> MPCParams:
    """``params`` if its word-valued fields hold one of their words, else ValueError (any other word
    would act as one of them: an unknown ``hold_position`` as "always")."""
    if params.hold_position not in HOLD_POSITIONS:
        raise ValueError(f"MPCParams 'hold_position' is one of {', '.join(HOLD_POSITIONS)}, "
                         f"got {params.hold_position!r}")
    return params


DEFAULTS_BEFORE = (("max_flight", 0), ("narrow_long", 0.85))
"""The ``MPCParams`` fields whose default changed, with their value before (2026-12-21: ``max_flight``
0 -> 8, ``narrow_long`` 0.85 -> 0.95). A stored set of changes (``DistillConfig.teacher_set``)
always names them, so one that does not was stored before the change, when the field had the
value here (``as_stored``)."""


def stating_defaults(fields) -> tuple:
    """(name, value) pairs with every ``DEFAULTS_BEFORE`` field named: at today's default where not given."""
    pairs = tuple(tuple(kv) for kv in (fields.items() if isinstance(fields, dict) else fields))
    given, now = {k for k, _ in pairs}, MPCParams()
    return pairs + tuple((k, getattr(now, k)) for k, _ in DEFAULTS_BEFORE if k not in given)


def as_stored(fields) -> list[list]:
    """A stored (name, value) list read by its date: a ``DEFAULTS_BEFORE`` field it lacks at its value before."""
    pairs = [list(kv) for kv in fields or []]
    given = {k for k, _ in pairs}
    return pairs + [[k, v] for k, v in DEFAULTS_BEFORE if k not in given]


def settings(params: MPCParams) -> dict:
    """Every field of ``params`` as {name: JSON value}, sorted; the parts' as ``srb.<field>`` and
    ``swing.<field>``, the names ``override`` takes (so ``override(MPCParams(), settings(p))``
    builds ``p`` again). A run folder stores it (``MPCReference.describe``): what a reference column
    was walked with, whatever the defaults are when it is read."""
    out = {}
    for name, value in vars(params).items():
        if name in ("srb", "swing"):
            out.update({f"{name}.{k}": _plain(v) for k, v in vars(value).items()})
        else:
            out[name] = _plain(value)
    return dict(sorted(out.items()))


def _plain(value):
    """A field's value as JSON holds it: arrays and tuples as lists."""
    return value.tolist() if isinstance(value, np.ndarray) else list(value) if isinstance(value, tuple) else value


def settings_id(values: dict) -> str:
    """The first 12 hex digits of the sha256 of ``settings`` (canonical JSON): equal ids, equal controllers."""
    import hashlib
    import json

    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:12]


def parse_fields(items) -> dict:
    """``FIELD=VALUE`` strings (``srb.`` and ``swing.`` prefixes reach the parts) as {field: value}.

    Values are Python literals (numbers, strings, booleans, tuples); ValueError names a malformed item.
    """
    import ast

    fields = {}
    for item in items:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ValueError(f"{item!r} is not FIELD=VALUE")
        try:
            fields[key.strip()] = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError):
            raise ValueError(f"{item!r}: {value!r} is not a number, string, bool or tuple") from None
    return fields


def override(params: MPCParams, fields) -> MPCParams:
    """A copy of ``params`` with ``fields`` ({name: value} or (name, value) pairs) set.

    A name is a field of ``MPCParams`` or ``srb.<field>`` / ``swing.<field>``; ValueError on an
    unknown name or a value of another kind than the field's (a number for a number, a bool for a
    bool, a tuple for a tuple, numbers of the same shape for an array; ``srb.mu`` may be None or a
    number).
    """
    import copy

    out = copy.deepcopy(params)
    for key, value in dict(fields).items():
        target, attr = _field(out, key)
        current = getattr(target, attr)
        if not _same_kind(current, value):
            raise ValueError(f"MPCParams {key!r} takes a {type(current).__name__}, got {value!r}")
        setattr(target, attr, np.asarray(value, dtype=float) if isinstance(current, np.ndarray)
                else tuple(value) if isinstance(value, list) else value)
    return check(out)  # setattr on the copy passes by __post_init__


def _field(params: MPCParams, key: str):
    """(the object holding ``key``, its attribute name): ``srb.`` and ``swing.`` reach the parts."""
    part, _, attr = key.rpartition(".")
    target = {"": params, "srb": params.srb, "swing": params.swing}.get(part)
    if target is None or not attr or attr.startswith("_") or not hasattr(target, attr):
        names = sorted(f for f in vars(params) if f not in ("srb", "swing"))
        raise ValueError(f"MPCParams has no field {key!r} (fields: {', '.join(names)}; srb.*, swing.*)")
    return target, attr


def _same_kind(current, value) -> bool:
    if current is None or value is None:
        return value is None or isinstance(value, (int, float)) and not isinstance(value, bool)
    if isinstance(current, bool) or isinstance(value, bool):
        return isinstance(current, bool) and isinstance(value, bool)
    if isinstance(current, (int, float)):
        return isinstance(value, (int, float)) and (isinstance(current, float) or isinstance(value, int))
    if isinstance(current, np.ndarray):  # a weight vector (srb.q): numbers of the same shape
        return np.shape(value) == current.shape and np.issubdtype(np.asarray(value).dtype, np.number)
    if isinstance(current, (tuple, list)):
        return isinstance(value, (tuple, list)) and len(value) == len(current)
    return isinstance(value, type(current))


def changes(fields) -> list[list]:
    """The (name, value) pairs of ``fields`` that differ from ``MPCParams()``'s, sorted, as lists
    (two settings with the same ``changes`` build the same controller)."""
    base, got = MPCParams(), override(MPCParams(), fields)
    out = []
    for key in sorted(dict(fields)):
        was, now = (getattr(*_field(p, key)) for p in (base, got))
        if not np.array_equal(np.asarray(was, dtype=object), np.asarray(now, dtype=object)):
            out.append([key, _plain(now)])
    return out
