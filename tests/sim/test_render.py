"""Rendered clips (issue 24): frames of a known state, the clip window, the replay, the video files."""

import os
import subprocess
import sys

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.render.clips import CLIP_S, FPS, clip_window, frame_steps
from saytap_eval.sim.render.gl import choose_backend, worker_env
from saytap_eval.sim.render.video import check_video_path, write_video

pytest.importorskip("mujoco")

# Draws the standing A1 twice in a fresh process (MUJOCO_GL is read when mujoco is imported):
# all four feet in stance, then all four in swing.
_DRAW = """
import sys, numpy as np
from saytap_eval.sim.a1 import DEFAULT_POSE
from saytap_eval.sim.render.scene import FrameRenderer
q = np.zeros(19); q[2] = 0.30; q[3] = 1.0; q[7:] = DEFAULT_POSE
with FrameRenderer() as r:
    stance, swing = r.render(q, np.ones(4)), r.render(q, np.zeros(4))
np.savez(sys.argv[1], stance=stance, swing=swing)
"""


def _backend():
    backend, note = choose_backend()
    if backend is None:
        pytest.skip(note)
    return backend


def _red(frame):
    f = frame.astype(int)
    return int(((f[..., 0] > 150) & (f[..., 1] < 90) & (f[..., 2] < 90)).sum())


def test_a_rendered_frame_of_a_known_state_is_not_blank_and_stance_differs_from_swing(tmp_path):
    backend = _backend()
    out = tmp_path / "frames.npz"
    env = worker_env(backend, dict(os.environ))
    subprocess.run([sys.executable, "-c", _DRAW, str(out)], env=env, check=True, timeout=120)
    with np.load(out) as z:
        stance, swing = z["stance"], z["swing"]
    assert stance.shape == (240, 320, 3) and stance.dtype == np.uint8
    for frame in (stance, swing):
        assert frame.std() > 15, "a blank frame"
        assert len(np.unique(frame.reshape(-1, 3) // 32, axis=0)) > 8, "too few colours for a robot on a grid"
        # the robot is in the middle: the centre differs from the floor at the bottom corners
        assert np.abs(frame[90:170, 110:230].mean((0, 1)) - frame[-20:, :20].mean((0, 1))).max() > 10
    assert _red(stance) > 40, "feet in stance are red"
    assert _red(swing) < 5, "feet in swing are not"
    assert np.abs(stance.astype(int) - swing).sum() > 0


def test_a_clip_covers_seconds_1_to_5_or_ends_at_the_fall():
    n = int(CLIP_S * 50)
    assert clip_window(500, False) == (50, 50 + n)
    assert clip_window(400, True) == (400 - n, 400)  # a fall at 8 s: the 4 s that end there
    assert clip_window(90, True) == (0, 90)  # an early fall: all of it
    assert clip_window(150, False) == (0, 150)  # a short rollout: all of it
    ks = frame_steps(50, 250)  # every second control step (25 frames a second), and the last one
    assert ks[:3] == [50, 52, 54] and ks[-1] == 249 and len(ks) == 200 // (50 // FPS) + 1
    assert frame_steps(0, 91)[-1] == 90  # the last step (the fall) is always drawn


def test_replay_keeps_the_closed_loops_contacts_and_its_poses():
    from saytap_eval.sim.controllers.names import resolve_controller
    from saytap_eval.sim.render.replay import replay
    from saytap_eval.sim.rollout import simulate

    policy = resolve_controller(None)
    ts = [Template.from_rows(["11110000", "00001111", "00001111", "11110000"], v) for v in (0.5, 1.0)]
    measured = simulate(ts, policy, seconds=2.0, seed=3)
    again = replay(ts[1:], policy, seconds=2.0, seed=3)  # another batch: the same rollout
    short = replay(ts[:1], policy, seconds=2.0, seed=3, max_steps=[30])[0]
    r, m = again[0], measured[1]
    assert r.steps == m.steps == 100 and r.status == m.status == "ok"
    assert np.array_equal(r.realized, m.realized)
    assert np.allclose(r.qpos[:m.steps, :3], m.pos, atol=1e-4)
    assert r.qpos.shape == (101, 19) and np.isfinite(r.qpos).all()
    assert short.steps == 30 and np.array_equal(short.realized, measured[0].realized[:, :30])


@pytest.mark.parametrize("suffix", [".mp4", ".gif", ".webp"])
def test_videos_are_written_by_extension_and_read_back(tmp_path, suffix):
    import imageio.v3 as iio
    from PIL import Image

    frames = [np.full((240, 320, 3), 20 * k, dtype=np.uint8) for k in range(6)]
    path = tmp_path / f"clip{suffix}"
    size = write_video(path, frames, fps=FPS)
    assert size == path.stat().st_size > 0
    if suffix == ".mp4":
        back = np.stack(list(iio.imiter(path, plugin="FFMPEG")))
        assert back.shape == (6, 240, 320, 3)
        assert abs(float(back[-1].mean()) - 100) < 3  # the last frame is the last one written
    else:
        with Image.open(path) as im:
            assert im.n_frames == 6 and im.size == (320, 240)
    with pytest.raises(ValueError, match="must end in"):
        check_video_path(tmp_path / "clip.avi")


def test_simulate_video_writes_a_deterministic_mp4(tmp_path, capsys):
    _backend()
    from saytap_eval.cli.main import main

    tpl = tmp_path / "trot.txt"
    tpl.write_text("FL: 11110000\nFR: 00001111\nRL: 00001111\nRR: 11110000\n")
    sizes = []
    for k in range(2):
        out = tmp_path / f"trot{k}.mp4"
        assert main(["simulate", "--template", str(tpl), "--velocity", "1.0", "--seconds", "1", "--seed", "2",
                     "--video", str(out)]) == 0
        sizes.append(out.read_bytes())
    assert "video " in capsys.readouterr().out
    assert sizes[0] == sizes[1] and len(sizes[0]) > 5000  # same seed, same file
    assert main(["simulate", "--template", str(tpl), "--video", str(tmp_path / "x.avi")]) == 2


def test_a_fall_is_replayed_to_the_fall_and_drawn_past_it():
    from saytap_eval.sim.controllers.base import Policy
    from saytap_eval.sim.render.replay import replay
    from saytap_eval.sim.rollout import simulate

    class Collapse(Policy):
        """HAND-WRITTEN: targets far past the joint ranges fold the legs; any robot falls."""

        name = "collapse"

        def act(self, obs):
            return np.tile(np.array([0.0, 6.0, 6.0] * 4, dtype=np.float32), (len(obs), 1))

    t = Template.from_rows(["1111", "1111", "1111", "1111"], 0.0)
    measured = simulate([t], Collapse(), seconds=3.0)[0]
    assert measured.fell, "the hand-written controller must make the robot fall"
    r = replay([t], Collapse(), seconds=3.0, tail_s=0.6)[0]
    assert r.steps == measured.steps and r.status == "fell" and np.array_equal(r.realized, measured.realized)
    assert clip_window(r.steps, True)[1] == r.steps  # the clip ends at the fall ...
    assert r.after_fall.shape == (30, 19) and r.after_fall_contacts.shape == (4, 30)  # ... and goes on 0.6 s
    assert np.isfinite(r.after_fall).all() and r.after_fall[:, 2].min() < 0.25  # the trunk is down
