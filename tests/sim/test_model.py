"""The A1 model: loads, matches the published parameters, stands; the committed file matches its builder."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER  # noqa: E402
from saytap_eval.sim.mjcf import ASSET, build_xml  # noqa: E402
from saytap_eval.sim.model import load_model  # noqa: E402


def test_committed_mjcf_is_the_builders_output():
    assert ASSET.read_text() == build_xml()


def test_model_has_published_mass_and_menagerie_order():
    m = load_model()
    assert m.nu == 12 and m.nq == 19
    assert abs(m.body_subtreemass[m.body("trunk").id] - 12.453) < 1e-6
    names = [m.actuator(i).name for i in range(m.nu)]
    assert names[::3] == [f"{f}_hip" for f in MENAGERIE_FOOT_ORDER]
    assert m.opt.timestep == 0.005 and m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL and m.opt.impratio == 1


def test_model_stands_on_four_feet_holding_the_default_pose():
    from saytap_eval.sim.config import DEFAULT_POSE

    m = load_model()
    d = mujoco.MjData(m)
    d.qpos[2], d.qpos[3] = 0.35, 1.0
    d.qpos[7:] = d.ctrl[:] = DEFAULT_POSE
    mujoco.mj_step(m, d, nstep=400)
    assert np.isfinite(d.qpos).all()
    assert 0.2 < d.qpos[2] < 0.35
    feet = d.sensordata[:4]
    assert (feet > 10).all(), feet  # each foot carries weight


def test_menagerie_adapter_adds_the_same_sensors_and_gains():
    # A Menagerie-like spec: our own tree without sites or sensors, with kp 100 servos.
    import re

    from saytap_eval.sim.model import adapt_spec

    xml = re.sub(r"\s*<site name=\"\w+_(foot|thigh|calf)_site\"[^>]*/>", "", build_xml())
    xml = re.sub(r"<sensor>.*</sensor>", "", xml, flags=re.S).replace('kp="20" kv="0.5"', 'kp="100"')
    spec = mujoco.MjSpec.from_string(xml)
    m = adapt_spec(spec).compile()
    ours = load_model()
    assert m.nsensordata == ours.nsensordata == 12
    assert [m.sensor(i).name for i in range(m.nsensor)] == [ours.sensor(i).name for i in range(ours.nsensor)]
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], 20)
    np.testing.assert_allclose(m.actuator_biasprm[:, :3], np.tile([0, -20, -0.5], (12, 1)))
    np.testing.assert_allclose(m.site_pos[m.site("FL_foot_site").id], ours.site_pos[ours.site("FL_foot_site").id])


def test_menagerie_source_needs_its_root(monkeypatch):
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    with pytest.raises(FileNotFoundError, match="MENAGERIE_ROOT"):
        load_model(source="menagerie")
