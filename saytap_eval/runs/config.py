"""Run configuration: a frozen dataclass; overrides make a copy (dataclasses.replace)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class RunConfig:
    """What one ``saytap-eval run`` does. The paper: 5 trials at temperature 0.5, top-1 each (Sec. 4.1).

    Attributes:
        interfaces: interface names to evaluate.
        commands: command ids.
        model: ``<provider>/<name>`` (``openai/gpt-4o``, ``local/qwen``, ``replay/<set>``) or
            ``replay`` for the shipped recording set. The provider's own options (endpoint, key
            variable, GGUF file) are not part of this config: each provider has its options object
            (:mod:`saytap_eval.harness.providers`).
        trials: samples per (interface, command).
        temperature: sampling temperature.
        max_tokens: answer length cap; long enough for a 4 x 26 pattern with some prose.
        concurrency: requests in flight at once.
        record: write received answers to ./results/recordings/<model>/.
        simulate: run accepted templates in the simulator (closed loop).
        sim_seconds: seconds per closed-loop rollout.
        structured: send each interface's JSON schema as ``response_format`` (saytap_eval/language/structured.py).
        sim_dynamics: the closed loop's dynamics preset (saytap_eval/sim/dynamics.py).
        sim_policy: the closed loop's controller weights (a policy.pt); None is the shipped default
            (the one ``policy/default.toml`` names), so controllers can be compared on the same answers.
        sim_controller: the closed loop's controller by name (``saytap-eval controllers``); None is
            the default; exclusive with ``sim_policy``.
        sim_envelope: let a learned controller with an envelope (``envelope.json`` beside its weights)
            stand on the templates it declines; False walks every template (the same weights without it).
        sim_reference: also execute every checker-accepted template with the reference controller
            (``mpc``), which tells an unwalkable pattern from a learned controller that failed.
        sim_seed: the closed loop's initial-state seed (the learned controller's and the reference's
            rollouts alike); a sweep's ``seeds`` axis sets it.
    """

    interfaces: tuple[str, ...] = ("ours",)
    commands: tuple[int, ...] = tuple(range(1, 31))
    model: str = "replay"
    trials: int = 5
    temperature: float = 0.5
    max_tokens: int = 256
    concurrency: int = 4
    record: bool = False
    simulate: bool = True
    sim_seconds: float = 10.0
    structured: bool = False
    sim_dynamics: str = "nominal"
    sim_policy: str | None = None
    sim_controller: str | None = None
    sim_envelope: bool = True
    sim_reference: bool = True
    sim_seed: int = 0

    def identity(self) -> dict:
        """The fields that define the experiment; ``--resume`` refuses when any of them changed."""
        d = asdict(self)
        for k in ("concurrency", "record"):
            d.pop(k)
        for k, default in (("sim_policy", None), ("sim_controller", None), ("sim_envelope", True), ("sim_reference", True),
                           ("sim_seed", 0)):
            if d[k] == default:
                d.pop(k)  # at its default: runs from before the option have the same identity
        d["interfaces"] = list(d["interfaces"])
        d["commands"] = list(d["commands"])
        return d

    @property
    def provider(self) -> str:
        """The provider's registry name: the part of ``model`` before the slash."""
        return self.model.partition("/")[0]

    @property
    def model_name(self) -> str:
        """The part of ``model`` after the slash (empty for plain ``replay``)."""
        return self.model.partition("/")[2]


def default_config() -> RunConfig:
    return RunConfig()


def option_dests(options: Any) -> dict[str, Any]:
    """A provider options object as ``{argparse dest: value}`` (what config.json keeps for resume)."""
    from dataclasses import fields

    out = {}
    for f in fields(options):
        flag = f.metadata.get("flag") if f.metadata else None
        if flag:
            out[flag.lstrip("-").replace("-", "_")] = getattr(options, f.name)
    return out
