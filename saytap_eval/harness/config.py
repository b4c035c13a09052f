"""Run configuration: a frozen dataclass; overrides make a copy (dataclasses.replace)."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class RunConfig:
    """What one ``saytap-eval run`` does. The paper: 5 trials at temperature 0.5, top-1 each (Sec. 4.1).

    Attributes:
        interfaces: interface names to evaluate.
        commands: command ids.
        model: ``replay[/<set>]``, ``openai/<name>`` or ``local/<name>``.
        trials: samples per (interface, command).
        temperature: sampling temperature.
        max_tokens: answer length cap; long enough for a 4 x 26 pattern with some prose.
        concurrency: requests in flight at once.
        base_url: OpenAI-compatible endpoint (openai provider).
        api_key_env: environment variable holding the key.
        gguf: model file for the local provider.
        record: write received answers to results/recordings/.
        simulate: run accepted templates in the simulator (closed loop).
        sim_seconds: seconds per closed-loop rollout.
    """

    interfaces: tuple[str, ...] = ("ours",)
    commands: tuple[int, ...] = tuple(range(1, 31))
    model: str = "replay"
    trials: int = 5
    temperature: float = 0.5
    max_tokens: int = 256
    concurrency: int = 4
    base_url: str = "https://api.openai.com/v1"
    api_key_env: str = "OPENAI_API_KEY"
    gguf: str | None = None
    record: bool = False
    simulate: bool = True
    sim_seconds: float = 10.0

    def identity(self) -> dict:
        """The fields that define the experiment; ``--resume`` refuses when any of them changed."""
        d = asdict(self)
        for k in ("concurrency", "record"):
            d.pop(k)
        d["interfaces"] = list(d["interfaces"])
        d["commands"] = list(d["commands"])
        return d


def default_config() -> RunConfig:
    return RunConfig()
