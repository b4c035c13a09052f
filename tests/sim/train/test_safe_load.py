"""No unpickling anywhere (issue 23 item 2): every load path of the package is weights_only or
allow_pickle=False, training's init, resume and warm starts included, and a size cap comes first."""

import pathlib
import re

import pytest

torch = pytest.importorskip("torch")

from saytap_eval.sim.controllers import policy as policy_mod  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy, PolicyLoadError  # noqa: E402
from saytap_eval.sim.train.warm_start import CheckpointError, load_checkpoint, load_start  # noqa: E402

PACKAGE = pathlib.Path(policy_mod.__file__).resolve().parents[2]
ROOT = PACKAGE.parent
SOURCES = sorted(PACKAGE.rglob("*.py")) + sorted((ROOT / "checkers").rglob("*.py"))


class Payload:
    """Unpickling this would create a file: the proof that a pickle ran code."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


def _calls(text: str, name: str) -> list[str]:
    """Each call of ``name(...)`` in ``text`` with its arguments (balanced parentheses, several lines)."""
    out = []
    for m in re.finditer(re.escape(name) + r"\(", text):
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        out.append(text[m.start():i])
    return out


def test_the_package_has_no_other_load_path():
    bad = []
    for path in SOURCES:
        text = path.read_text(encoding="utf-8")
        where = path.relative_to(ROOT)
        for call in _calls(text, "torch.load"):
            if "weights_only=True" not in call:
                bad.append(f"{where}: {call}")
        for call in _calls(text, "np.load") + _calls(text, "numpy.load"):
            if "allow_pickle=False" not in call:
                bad.append(f"{where}: {call}")
        for pat in (r"^\s*import (c?pickle|dill|shelve|marshal|joblib)\b", r"^\s*from (c?pickle|dill|shelve|marshal|joblib) ",
                    r"\bpickle\.loads?\(", r"allow_pickle=True", r"weights_only=False", r"\brunner\.load\(",
                    r"\.load_state_dict_from_url\(", r"torch\.jit\.load\("):
            for m in re.finditer(pat, text, re.M):
                bad.append(f"{where}: {m.group().strip()}")
    assert not bad, "load paths that may unpickle:\n" + "\n".join(bad)


def test_the_grep_sees_the_load_paths_it_checks():
    # the test above would pass on an empty list: prove it reads the files that load weights
    text = "".join(p.read_text(encoding="utf-8") for p in SOURCES)
    assert len(_calls(text, "torch.load")) >= 1 and len(_calls(text, "np.load")) >= 1


def _evil_checkpoint(tmp_path):
    marker = tmp_path / "pwned"
    evil = tmp_path / "checkpoint.pt"
    torch.save({"actor_state_dict": {}, "critic_state_dict": {}, "iter": 1, "infos": {"x": Payload(marker)}}, evil)
    return evil, marker


def test_a_crafted_training_checkpoint_is_refused_without_running(tmp_path):
    evil, marker = _evil_checkpoint(tmp_path)
    with pytest.raises(CheckpointError, match="could run code"):
        load_checkpoint(evil)
    with pytest.raises(CheckpointError, match="could run code"):
        load_start(None, evil, None)  # --init-from: refused before the runner is touched
    assert not marker.exists()


def test_train_resume_reads_the_checkpoint_without_runner_load():
    import inspect

    from saytap_eval.sim.train import ppo

    src = inspect.getsource(ppo.train)
    assert "runner.load(" not in src and "load_checkpoint(" in src


@pytest.mark.parametrize("content", [b"", b"garbage\x00" * 50])
def test_a_broken_checkpoint_is_a_clear_error(tmp_path, content):
    f = tmp_path / "checkpoint.pt"
    f.write_bytes(content)
    with pytest.raises(CheckpointError, match="checkpoint.pt: not an rsl_rl training checkpoint"):
        load_checkpoint(f)


def test_a_real_checkpoint_loads_weights_only():
    ckpt = ROOT / "policy" / "paper" / "training" / "checkpoint.pt"
    if not ckpt.exists():
        pytest.skip("the training checkpoints are not in this installation")
    blob = load_checkpoint(ckpt)
    assert {"actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter"} <= set(blob)


def test_an_oversized_file_is_refused_before_it_is_read(tmp_path, monkeypatch):
    monkeypatch.setattr(policy_mod, "MAX_WEIGHTS_BYTES", 1000)
    big = tmp_path / "policy.pt"
    big.write_bytes(b"\0" * 2000)
    monkeypatch.setattr(torch, "load", lambda *a, **k: pytest.fail("read before the size was checked"))
    with pytest.raises(PolicyLoadError, match="larger than"):
        MLPPolicy(big)
    with pytest.raises(CheckpointError, match="larger than"):
        load_checkpoint(big)
