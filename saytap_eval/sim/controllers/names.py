"""Controllers by name: the learned ones shipped in ``policy/`` and the reference controller ``mpc``.

``default`` is the controller ``policy/default.toml`` names; every folder of ``policy/`` holding a
``policy.pt`` is a learned controller under the folder's name (``paper``, ``v2``, ``v3``, ``v4`` by
PPO; ``student``, distilled from the reference and fine-tuned by PPO with a cloning term).
A registry entry is a :class:`ControllerSpec`; loading the weights (torch) happens in ``load``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Callable

from saytap_eval.errors import UsageError
from saytap_eval.paths import policy_dir
from saytap_eval.registry import Registry
from saytap_eval.sim.controllers import envelope as envelopes
from saytap_eval.sim.controllers.base import Controller
from saytap_eval.sim.controllers.default import DEFAULT_FILE, default_name
from saytap_eval.sim.controllers.policy import MLPPolicy


@dataclass(frozen=True)
class ControllerSpec:
    """One controller by name.

    Attributes:
        name: what ``--controller`` takes.
        load: ``() -> Controller`` (imports torch or the solver lazily).
        summary: one line for ``saytap-eval controllers``, or a ``() -> str`` that reads it (a
            learned controller's card and envelope are read when the line is asked for, not when
            the names are registered: every command imports the registry).
        path: the weights file of a learned controller (None for a reference controller).
    """

    name: str
    load: Callable[[], Controller]
    summary: str | Callable[[], str] = ""
    path: Path | None = None

    def line(self) -> str:
        """The summary line (read now when it is a function)."""
        return self.summary() if callable(self.summary) else self.summary


REGISTRY: Registry[ControllerSpec] = Registry("controller", builtins=("saytap_eval.sim.controllers.names",))


def _card_line(folder: Path) -> str:
    """A learned controller's line: its training size from its card, where the card is, and an envelope."""
    line = _card_text(folder)
    path = folder / envelopes.FILE
    if path.is_file():  # its weights are checked on load (envelope.beside); a bad file is named there
        try:
            env = envelopes.read(path)
            cells, far = len(env.declined), env.novelty_threshold is not None
        except envelopes.EnvelopeError:
            cells, far = "?", False
        line = f"{line}; envelope: stands on {cells} cells and on unseen{' or far' if far else ''} templates"
    return line


def _card_text(folder: Path) -> str:
    card = folder / "CARD.md"
    if not card.is_file():
        return f"learned (PPO), {folder.name}/policy.pt, no card"
    lines = card.read_text(errors="replace").splitlines()
    trained = next((line[2:].strip() for line in lines if line.startswith("- iterations:")), None)
    if trained is not None and any(line.startswith("A student distilled from the reference") for line in lines):
        return f"learned (distilled from mpc, PPO fine-tune) {trained}; card policy/{folder.name}/CARD.md"[:200]
    if trained is not None:
        return f"learned (PPO) {trained}; card policy/{folder.name}/CARD.md"[:200]
    rounds = next((line[2:].split(";")[0].strip() for line in lines if " teacher labels" in line and line.startswith("- ")), "")
    return f"learned (distilled from mpc) {rounds}; card policy/{folder.name}/CARD.md"[:200]


def _learned(path: Path) -> Callable[[], Controller]:
    def load() -> Controller:
        return MLPPolicy(path)

    return load


def _register_learned() -> None:
    if not policy_dir().is_dir():
        return
    for weights in sorted(policy_dir().glob("*/policy.pt")):
        name = weights.parent.name
        REGISTRY.register(name, ControllerSpec(name, _learned(weights), partial(_card_line, weights.parent), weights))
    if (policy_dir() / DEFAULT_FILE).is_file():
        try:
            target = default_name()
        except UsageError:
            return  # named when the default is asked for, not when the names are listed
        weights = policy_dir() / target / "policy.pt"
        REGISTRY.register("default", ControllerSpec("default", _learned(weights), f"= {target}", weights))


def _mpc() -> Controller:
    from saytap_eval.sim.controllers.mpc import MPCReference

    return MPCReference()


REFERENCE = "mpc"
"""The reference controller's name: the closed loop's upper bound and feasibility oracle."""


def _register_reference() -> None:
    card = policy_dir() / REFERENCE / "CARD.md"
    summary = "reference: convex MPC over the template's schedule (true base state; proxsuite)"
    REGISTRY.register(REFERENCE, ControllerSpec(REFERENCE, _mpc, summary + (f"; card policy/{REFERENCE}/CARD.md"
                                                                           if card.is_file() else "")))


def get_controller(name: str) -> ControllerSpec:
    """The controller registered as ``name``; an unknown name lists the registered ones (exit 2)."""
    try:
        return REGISTRY.get(name)
    except KeyError as exc:
        raise UsageError(str(exc)) from None


def names() -> list[str]:
    return REGISTRY.names()


def resolve_controller(name: str | None = None, path: str | Path | None = None, envelope: bool = True) -> Controller:
    """The controller to run: by name (``--controller``), from a weights file (``--policy``), or the
    default. The one place that decides which controller is loaded; errors are exit 2.
    ``envelope=False`` drops a learned controller's envelope (``run --no-envelope``): it walks every template.
    """
    if name is not None and path is not None:
        raise UsageError("give --controller NAME or --policy FILE, not both")
    if path is not None:
        try:
            return MLPPolicy(path, envelope=envelope)
        except FileNotFoundError:
            raise UsageError(f"--policy {path}: no such file (a controller's policy.pt, e.g. policy/paper/policy.pt)") from None
    spec = get_controller(name or "default")
    try:
        # a learned controller without its envelope is loaded without reading it (a bad file cannot stop the run)
        return spec.load() if envelope or spec.path is None else MLPPolicy(spec.path, envelope=False)
    except FileNotFoundError as exc:
        raise UsageError(f"controller {spec.name!r}: {exc}") from None


def listing() -> str:
    """One line per controller (``saytap-eval controllers``)."""
    width = max([8, *map(len, names())])
    return "\n".join(f"{n:<{width}} {REGISTRY.get(n).line()}" for n in names())


_register_learned()
_register_reference()
