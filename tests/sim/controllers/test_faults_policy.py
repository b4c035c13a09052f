"""`--policy` files run no code: weights load with torch.load(weights_only=True); anything else is exit 2."""

import pathlib

import pytest

torch = pytest.importorskip("torch")

from saytap_eval.cli.main import main  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy, PolicyLoadError, build_mlp  # noqa: E402


class Payload:
    """Unpickling this would create a file: the proof that a pickle ran code."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


def test_the_shipped_controller_loads_safely():
    p = MLPPolicy()  # the default's weights, whatever observation they were trained on
    assert p.act(torch.zeros(2, p.obs.dim).numpy()).shape == (2, 12)


def test_a_crafted_pickle_is_refused_without_running(tmp_path):
    marker = tmp_path / "pwned"
    evil = tmp_path / "evil.pt"
    torch.save({"mlp": build_mlp().state_dict(), "hidden": [512, 256, 128], "meta": {"x": Payload(marker)}}, evil)
    with pytest.raises(PolicyLoadError, match="could run code"):
        MLPPolicy(evil)
    assert not marker.exists()


@pytest.mark.parametrize("content", [b"", b"garbage\x00\x01" * 100, b"PK\x03\x04 not really a zip"])
def test_garbage_is_a_clear_error(tmp_path, content):
    f = tmp_path / "bad.pt"
    f.write_bytes(content)
    with pytest.raises(PolicyLoadError, match="not a controller weights file"):
        MLPPolicy(f)


def test_weights_of_another_shape_are_refused(tmp_path):
    f = tmp_path / "small.pt"
    torch.save({"mlp": build_mlp(hidden=(8,)).state_dict(), "hidden": [16]}, f)
    with pytest.raises(PolicyLoadError, match="do not fit"):
        MLPPolicy(f)
    torch.save([1, 2, 3], f)
    with pytest.raises(PolicyLoadError, match="expected a dict"):
        MLPPolicy(f)


def test_simulate_with_a_garbage_policy_is_exit_2(tmp_path, capsys):
    pytest.importorskip("mujoco")
    t = tmp_path / "t.txt"
    t.write_text("\n".join(["1" * 26] * 4))
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not weights")
    assert main(["simulate", "--template", str(t), "--policy", str(bad), "--seconds", "1"]) == 2
    err = capsys.readouterr().err
    assert "not a controller weights file" in err and "Traceback" not in err
