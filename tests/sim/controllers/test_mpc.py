"""The convex-MPC reference controller (issue 19): the QP on hand-made states, the rollout's format,
and closed-loop behaviour on a trot and three-legged stands; same seed, same rollout."""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("proxsuite")

from saytap_eval.language.template import Template  # noqa: E402
from saytap_eval.sim import rollout as sim_rollout  # noqa: E402
from saytap_eval.sim.controllers.mpc import MPCReference, srb  # noqa: E402
from saytap_eval.sim.controllers.mpc.qp import QPSolver  # noqa: E402
from saytap_eval.sim.controllers.mpc.rollout import rollout  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402


def simulate(templates, seconds, seed=0, dynamics=None):
    """The closed loop's own entry point with the reference controller (one process: tests stay small)."""
    return sim_rollout.simulate(templates, MPCReference(processes=1), seconds=seconds, seed=seed, dynamics=dynamics)

ARMS = np.array([[0.18, -0.13, -0.28], [0.18, 0.13, -0.28], [-0.18, -0.13, -0.28], [-0.18, 0.13, -0.28]])


def _solve(contacts, x0=None, mu=0.6):
    p = srb.SRBParams(mu=mu)
    N = len(contacts)
    if x0 is None:
        x0 = np.zeros(13)
        x0[5], x0[12] = 0.28, -srb.GRAVITY
        x0[9] = 0.3  # moving, and rolled a little: the QP must push sideways and forward
        x0[0] = 0.05
    ref = np.tile(x0, (N, 1))
    ref[:, 0], ref[:, 9] = 0.0, 0.5
    arms = np.tile(ARMS, (N, 1, 1))
    qp = srb.build_qp(x0, ref, np.eye(3), arms, contacts, p)
    x = QPSolver().solve(qp["H"], qp["g"], qp["C"], qp["l"], qp["u"], qp["lb"], qp["ub"])
    return p, qp, x


def test_qp_respects_pyramid_bounds_and_swing_legs():
    trot = np.array([[1, 0, 0, 1]] * 6 + [[0, 1, 1, 0]] * 6, dtype=bool)  # Menagerie FR, FL, RR, RL
    p, qp, x = _solve(trot)
    assert len(x) == 3 * trot.sum()  # swing legs have no variables at all
    assert all(trot[j, i] for j, i in qp["index"])
    f = x.reshape(-1, 3)
    tol = 1e-3
    assert (np.abs(f[:, 0]) + np.abs(f[:, 1]) <= p.mu * f[:, 2] + tol).all()
    assert (f[:, 2] >= p.f_min - tol).all() and (f[:, 2] <= p.f_max + tol).all()
    for j in range(len(trot)):
        fj = srb.forces_by_leg(x, qp["index"], j)
        assert np.allclose(fj[~trot[j]], 0.0)
    # stance legs carry about the weight
    total = srb.forces_by_leg(x, qp["index"], 0)[:, 2].sum()
    assert 0.7 * p.mass * srb.GRAVITY < total < 1.6 * p.mass * srb.GRAVITY


def test_condensed_cost_equals_the_cost_of_the_simulated_horizon():
    """U^T H U + 2 g^T U + const is the horizon's cost from stepping x_{j+1} = A_d x_j + B_j u_j one
    step at a time (the condensing, checked against the recursion it replaces), for random forces."""
    rng = np.random.default_rng(3)
    p = srb.SRBParams(mu=0.6)
    N, dt = 8, p.dt
    x0 = rng.normal(size=13)
    x0[12] = -srb.GRAVITY
    ref = rng.normal(size=(N, 13))
    arms = rng.normal(size=(N, 4, 3)) * 0.2
    contacts = rng.random((N, 4)) < 0.6
    R = srb.rot_z(0.4) @ np.array([[1, 0, 0], [0, np.cos(0.2), -np.sin(0.2)], [0, np.sin(0.2), np.cos(0.2)]])
    qp = srb.build_qp(x0, ref, R, arms, contacts, p)
    iw_inv = np.linalg.inv(R @ p.inertia @ R.T)
    A, _ = srb.continuous(x0[2], iw_inv, np.zeros((0, 3)), p.mass)
    Ad, Bmap = np.eye(13) + A * dt + A @ A * dt * dt / 2, np.eye(13) * dt + A * dt * dt / 2
    n_st = contacts.sum(1)

    def cost(U):
        x, c, t = x0.copy(), 0.0, 0
        for j in range(N):
            legs = np.flatnonzero(contacts[j])
            u = U[3 * t:3 * (t + len(legs))]
            t += len(legs)
            _, Bc = srb.continuous(x0[2], iw_inv, arms[j, legs], p.mass)
            x = Ad @ x + Bmap @ Bc @ u
            u_g = np.tile([0.0, 0.0, p.mass * srb.GRAVITY / max(1, n_st[j])], len(legs))
            c += (p.q * (x - ref[j]) ** 2).sum() + p.alpha * ((u - u_g) ** 2).sum()
        return c

    n = len(qp["g"])
    for _ in range(3):
        U = rng.normal(size=n) * 30
        assert np.isclose(cost(U) - cost(np.zeros(n)), U @ qp["H"] @ U + 2 * qp["g"] @ U, rtol=1e-9)


def test_rollout_format_matches_policy_rollout():
    t = build("TROT", 26, 0.5, 0.5)
    raw = rollout([t], seconds=0.4, seed=0)
    assert set(raw) == {"desired", "realized", "vx", "pos", "yaw", "tilt", "steps", "status", "horizon"}
    assert raw["tilt"].shape == (1, 20) and np.nanmax(raw["tilt"]) < 10  # a trot stays about upright
    assert raw["desired"].dtype == np.uint8 and raw["desired"].shape == (1, 4, 20)
    assert raw["realized"].dtype == np.uint8 and raw["realized"].shape == (1, 4, 20)
    assert raw["pos"].shape == (1, 20, 3) and raw["horizon"] == 20
    # the first pose is A1Env's initial state for this template and seed
    from saytap_eval.sim.config import eval_config
    from saytap_eval.sim.env import A1Env

    env = A1Env(eval_config(1, 0), fixed_templates=[t])
    assert np.allclose(raw["pos"][0, 0], env.state[0, 1:4])


def test_trot_tracks_contacts_and_velocity():
    t = build("TROT", 26, 0.5, 0.5)  # diagonal pairs FL+RR / FR+RL
    r = simulate([t], seconds=5.0, seed=0)[0]
    assert not r.fell
    assert r.contact_agreement >= 0.9
    assert abs(r.mean_vx - 0.5) <= 0.1  # measure() leaves the first second out


@pytest.mark.parametrize("foot", [0, 3])
def test_three_legged_stand_holds(foot):
    t = build("STAND_3LEGS", 26, 1.0, foot=foot)
    r = simulate([t], seconds=4.0, seed=0)[0]
    assert not r.fell
    assert r.contact_agreement >= 0.9


def test_same_seed_same_rollout():
    ts = [build("PACE", 14, 0.5, 0.5), Template.from_rows(["1" * 10] * 4, 0.0)]
    a = rollout(ts, seconds=1.0, seed=3, dynamics="push")
    b = rollout(ts, seconds=1.0, seed=3, dynamics="push")
    for k in ("desired", "realized", "steps"):
        assert np.array_equal(a[k], b[k])
    for k in ("vx", "pos", "yaw"):
        assert np.array_equal(a[k], b[k], equal_nan=True)
    # batch-independent: the second template alone gives the same rollout
    c = rollout(ts[1:], seconds=1.0, seed=3, dynamics="push")
    assert np.array_equal(a["realized"][1:], c["realized"])


def test_repeat_rollouts_of_a_long_flight_bound_are_identical():
    """ProxQP's solve is not bit-for-bit repeatable (last digits of the same QP differ between calls);
    on this model-written bound (a 0.26 s flight landing on the front pair, cut at max_flight) the
    unrounded forces gave three different rollouts in one process. Rounded to the solver's tolerance
    (``QPSolver.decimals``), they are one."""
    t = Template.from_rows(["1" * 9 + "0" * 17, "1" * 9 + "0" * 17, "0000" + "1" * 9 + "0" * 13,
                            "0000" + "1" * 9 + "0" * 13], 0.0)
    runs = [rollout([t], seconds=2.0, seed=0) for _ in range(3)]
    for r in runs[1:]:
        assert np.array_equal(runs[0]["vx"], r["vx"], equal_nan=True)
        assert np.array_equal(runs[0]["pos"], r["pos"], equal_nan=True)
    H, g = np.diag([2.0, 3.0]), np.array([-1.0, -1.0 / 3.0])
    s = QPSolver()
    x = s.solve(H, g, np.ones((1, 2)), np.array([-10.0]), np.array([10.0]), -np.ones(2), np.ones(2))
    assert s.decimals == 4 and np.array_equal(x, np.round(x, 4)) and np.allclose(x, [0.5, 1.0 / 9.0], atol=1e-4)


def test_mpc_is_a_controller_by_name():
    from saytap_eval.sim.controllers.names import REFERENCE, get_controller, names

    assert REFERENCE == "mpc" and "mpc" in names()
    assert isinstance(get_controller("mpc").load(), MPCReference)


@pytest.mark.skipif(not __import__("shutil").which("pgrep") or not __import__("os").path.isdir("/proc"),
                    reason="needs pgrep and /proc")
def test_sigterm_ends_the_worker_processes_too(tmp_path):
    """A terminated run leaves no MPC worker behind (they once inherited the CLI's raising handler)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    for i in range(4):
        (tmp_path / f"t{i}.txt").write_text("\n".join(["1" * 13 + "0" * 13, "0" * 13 + "1" * 13,
                                                       "0" * 13 + "1" * 13, "1" * 13 + "0" * 13]))
    p = subprocess.Popen([sys.executable, "-m", "saytap_eval", "simulate", "--template", str(tmp_path),
                          "--controller", "mpc", "--seconds", "60"], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline, kids = time.monotonic() + 60, []
    while time.monotonic() < deadline and len(kids) < 2:
        time.sleep(0.5)
        kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
    assert len(kids) >= 2, "the workers never started"
    os.killpg(p.pid, signal.SIGTERM)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 143 and "Traceback" not in err

    def alive(pid):
        try:
            return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
        except FileNotFoundError:
            return False

    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(k) for k in kids):
        time.sleep(0.2)
    assert not any(alive(k) for k in kids)


LONG_JUMP = Template.from_rows(["1" * 9 + "0" * 17] * 4, 0.0)
"""A pronk of 0.18 s stance and 0.34 s flight (a training draw): the takeoff's forces reach f_max and
the jump falls short, so the body comes down before the scheduled landing."""


def test_flight_legs_land_a_short_jump_on_standing_legs():
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    plain = rollout([LONG_JUMP], seconds=2.0, seed=0)
    legs = rollout([LONG_JUMP], seconds=2.0, seed=0, params=MPCParams(flight_legs=True))
    assert plain["status"][0] != "ok" and plain["steps"][0] < 30  # folded legs at the first landing
    assert legs["status"][0] == "ok"
    # it lands before the schedule says so (the early cells are realized down, desired up)
    first_flight = slice(9, 25)
    assert legs["realized"][0, :, first_flight].all(axis=0).any()
    assert not legs["desired"][0, :, first_flight].any()


def test_max_stroke_walks_a_long_pronk_stance_slower_instead_of_falling():
    """A 1 m/s pronk standing 0.38 s on all four feet (a 0.38 m stroke) leaves the legs at full reach
    before each takeoff; capped at a 0.22 m stroke it pronks at 0.58 m/s and stays up."""
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    t = Template.from_rows(["1111111111111111111000000"] * 4, 1.0)
    plain = rollout([t], seconds=2.0, seed=0, params=MPCParams(flight_legs=True))
    capped = rollout([t], seconds=2.0, seed=0, params=MPCParams(flight_legs=True, max_stroke=0.22))
    assert plain["status"][0] != "ok"
    assert capped["status"][0] == "ok"
    assert np.nanmean(capped["vx"][0, 50:]) == pytest.approx(0.22 / 0.38, abs=0.08)


def test_flight_legs_leave_a_trots_brief_flights_alone():
    """A trot at duty 0.4 has a flight between its pairs, a sixth of each swing: the swing's own lift stays."""
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    t = build("TROT", 20, 0.4, 0.5)
    assert (~t.pattern.any(axis=0)).any()  # it has flight columns
    plain = rollout([t], seconds=1.0, seed=0)
    legs = rollout([t], seconds=1.0, seed=0, params=MPCParams(flight_legs=True))
    assert np.array_equal(plain["pos"], legs["pos"], equal_nan=True)


def test_flight_tuck_lands_a_low_pronk_on_schedule():
    """The wide suite's T 20 pronk jumps lower than planned: with ``flight_legs`` alone its feet meet
    the ground two columns early in every 10-column flight; shortening the legs along the com's
    ballistic path (up to 3 cm) keeps them up for nine of the ten. A jump far short of its flight
    (``LONG_JUMP``) is not tucked for: it still lands early, on standing legs."""
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    t = build("PRONK", 20, 0.5, 0.0)

    def swing_recall(params):
        r = rollout([t], seconds=2.0, seed=0, params=params)
        assert r["status"][0] == "ok"
        desired, realized = r["desired"][0][:, 25:].astype(bool), r["realized"][0][:, 25:].astype(bool)
        return (~realized)[~desired].mean()

    assert swing_recall(MPCParams(flight_legs=True)) == pytest.approx(0.8)
    assert swing_recall(MPCParams(flight_legs=True, flight_tuck=0.03)) == pytest.approx(0.9)
    tucked = rollout([LONG_JUMP], seconds=2.0, seed=0, params=MPCParams(flight_legs=True, flight_tuck=0.03))
    assert tucked["status"][0] == "ok"
    assert tucked["realized"][0, :, 9:25].all(axis=0).any()


def test_the_flight_tuck_on_hand_made_states():
    """``_tuck`` on a pronk's flight: the fixed 2 cm at takeoff, fading to 0 at the landing, without
    ``flight_tuck``; with it, what lands the foot at the scheduled time on the com's ballistic path,
    capped at ``flight_tuck``, never less than the fixed tuck, and none for a jump short by
    ``FLIGHT_SHORT`` or more; outside a flight (no flight share) no tuck at all."""
    from types import SimpleNamespace

    from saytap_eval.sim.a1 import CONTROL_DT
    from saytap_eval.sim.controllers.mpc.controller import FLIGHT_SHORT, FLIGHT_TUCK, MPCController
    from saytap_eval.sim.controllers.mpc.params import MPCParams
    from saytap_eval.sim.model import load_model

    model, t = load_model(), build("PRONK", 20, 0.5, 0.0)
    plain = MPCController(model, t, MPCParams(flight_legs=True))
    tucked = MPCController(model, t, MPCParams(flight_legs=True, flight_tuck=0.03))
    k = int(np.flatnonzero(tucked.sched.flight_len)[0])  # the first flight column
    left = 0.5 * tucked.sched.flight_len[tucked.sched.column(k)] * CONTROL_DT  # half the flight to go

    def state(need: float, vz: float = 0.0):
        """A com height and vertical speed that land the com ``need`` below standing height on schedule."""
        z = tucked.height - need - vz * left + srb.GRAVITY * left**2 / 2
        return SimpleNamespace(qvel=np.array([0.0, 0.0, vz])), z

    d, z = state(0.05)
    assert plain._tuck(d, z, None, k) == 0.0 and tucked._tuck(d, z, None, k) == 0.0
    assert plain._tuck(d, z, 0.0, k) == pytest.approx(FLIGHT_TUCK) and plain._tuck(d, z, 0.5, k) == pytest.approx(FLIGHT_TUCK / 2)
    assert tucked._tuck(d, z, 0.5, k) == pytest.approx(0.03)  # 5 cm short: the cap
    assert tucked._tuck(*state(0.02, vz=-0.4), 0.5, k) == pytest.approx(0.02)  # on its way down, 2 cm short
    assert tucked._tuck(*state(-0.01), 0.5, k) == pytest.approx(FLIGHT_TUCK / 2)  # a high jump: the fixed tuck
    assert tucked._tuck(*state(FLIGHT_SHORT + 0.01), 0.5, k) == pytest.approx(FLIGHT_TUCK / 2)  # far short: standing legs
