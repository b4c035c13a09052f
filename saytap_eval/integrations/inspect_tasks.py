"""The SayTap benchmark as inspect_ai tasks: one per interface, found through inspect's entry point.

::

    pip install 'saytap-eval[inspect]'
    inspect eval saytap_eval/ours --model openai/gpt-4o --epochs 5 -T commands=basic --temperature 0.5
    inspect eval saytap_eval/gait --model mockllm/model -T commands=1,7,10 -T closed_loop=true
    saytap-eval import-inspect logs/<log>.eval --out results/inspect-ours

A task's dataset is the commands (``-T commands=basic|extended|all|1,3,6-8``; one sample per
command, its id the command's id), its input the interface's rendered prompt (the same text
``saytap-eval run`` sends), its solver one ``generate()``. Epochs are the trials: epoch ``e`` is
trial ``e - 1`` and seeds Baseline 1's pattern generator as ``saytap-eval run`` does. Scorers:

- ``saytap_checker``: the command's domain checker on the answer (C correct, I otherwise; the
  checker's reason is the explanation; the verdict, parse status and template are metadata);
- ``saytap_closed_loop`` (``-T closed_loop=true``): the template walked in the simulator by a
  controller (the default unless ``-T controller=NAME``), judged by the same checker on what the
  robot did; realized verdict, contact agreement, kappa and falls are metadata. Slow: one rollout
  per sample (``-T sim_seconds=10``, ``-T dynamics=nominal``).

``-T structured=true`` sends the interface's JSON schema as the response schema.

Accuracy is reported with its standard error clustered by command, like the run's interval.
"""

from __future__ import annotations

import asyncio
import inspect as _pyinspect
import threading
from typing import Any

from inspect_ai import Task, task
from inspect_ai.dataset import MemoryDataset, Sample
from inspect_ai.model import GenerateConfig, ResponseSchema
from inspect_ai.scorer import CORRECT, INCORRECT, Score, Target, accuracy, scorer, stderr
from inspect_ai.solver import TaskState, generate
from inspect_ai.util import JSONSchema

from saytap_eval.language.commands import get_command, select
from saytap_eval.language.interfaces import get_interface
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.language.judge import derive_seed, evaluate
from saytap_eval.language.prompts import render
from saytap_eval.language.structured import response_format

TASK_VERSION = 1
PACKAGE = "saytap_eval"
_SIM_LOCK = threading.Lock()  # one rollout at a time: MuJoCo and torch threads are the machine's
_CONTROLLERS: dict[str | None, Any] = {}


def _stderr():
    # clustered by command (the run's interval is too) where this inspect has clustered errors
    return stderr(cluster="command") if "cluster" in _pyinspect.signature(stderr).parameters else stderr()


def _trial(state: TaskState) -> int:
    return max(0, int(getattr(state, "epoch", 1) or 1) - 1)


def judge(interface: str, command_id: int, text: str, trial: int):
    """The run's own verdict for one answer: the same parser, builder, checker and trial seed."""
    return evaluate(interface, get_command(command_id), text or "", seed=derive_seed(interface, command_id, trial))


@scorer(metrics=[accuracy(), _stderr()], name="saytap_checker")
def saytap_checker(interface: str):
    """The command's domain checker on the model's answer."""
    async def score(state: TaskState, target: Target) -> Score:
        cid, trial = int(state.metadata["command"]), _trial(state)
        ev = judge(interface, cid, state.output.completion, trial)
        t = ev.template
        return Score(value=CORRECT if ev.verdict == "correct" else INCORRECT, answer=state.output.completion,
                     explanation=ev.reason,
                     metadata={"verdict": ev.verdict, "parse_status": ev.parse_status, "trial": trial,
                               "command": cid, "answer_format": ev.answer_format,
                               "velocity": t.velocity if t is not None else None,
                               "template": t.rows() if t is not None else None})
    return score


def _controller(name: str | None):
    from saytap_eval.sim.controllers.names import resolve_controller

    if name not in _CONTROLLERS:
        _CONTROLLERS[name] = resolve_controller(name)
    return _CONTROLLERS[name]


def walk(command_id: int, template, seconds: float, dynamics: str, controller: str | None, seed: int = 0) -> dict:
    """One template walked closed-loop and judged on what the robot did (the run's realized fields)."""
    from saytap_eval.language.realized import realized_fields
    from saytap_eval.sim.rollout import simulate

    with _SIM_LOCK:
        policy = _controller(controller)
        res = simulate([template], policy, seconds=seconds, seed=seed, dynamics=dynamics)[0]
    real = realized_fields(command_id, res.realized, res.vx, template.T, res.fell, res.steps, declined=res.declined)
    return {**real, "status": res.status, "fell": bool(res.fell), "contact_agreement": res.contact_agreement,
            "contact_kappa": res.contact_kappa, "mean_vx": res.mean_vx, "vx_error": res.vx_error,
            "controller": policy.describe().get("policy"), "dynamics": dynamics, "declined": res.declined}


@scorer(metrics=[accuracy(), _stderr()], name="saytap_closed_loop")
def saytap_closed_loop(interface: str, sim_seconds: float = 10.0, dynamics: str = "nominal",
                       controller: str | None = None):
    """The template walked by a controller, judged by the command's checker on the realized motion."""
    async def score(state: TaskState, target: Target) -> Score:
        cid, trial = int(state.metadata["command"]), _trial(state)
        ev = judge(interface, cid, state.output.completion, trial)
        if ev.template is None:  # nothing to walk: a failure, as in the run's realized accuracy
            return Score(value=INCORRECT, explanation=f"not executed: {ev.reason}",
                         metadata={"executed": False, "realized_verdict": None, "verdict": ev.verdict})
        out = await asyncio.to_thread(walk, cid, ev.template, float(sim_seconds), dynamics, controller)
        agree = out.get("contact_agreement")
        return Score(value=CORRECT if out.get("realized_verdict") == "correct" else INCORRECT,
                     explanation=f"{out.get('realized_reason')} (contact agreement "
                                 f"{agree if agree is None else round(agree, 3)}, fell {out['fell']})",
                     metadata={"executed": True, "verdict": ev.verdict, **{k: _plain(v) for k, v in out.items()}})
    return score


def _plain(v: Any) -> Any:
    """A JSON-able metadata value (numpy scalars and arrays become numbers and lists)."""
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _spec(commands: Any) -> str:
    """``-T commands=1,7`` reaches a task as a list (inspect splits on commas); a single id as an int."""
    if isinstance(commands, (list, tuple)):
        return ",".join(str(c).strip() for c in commands)
    return str(commands).strip()


def _bool(v: Any) -> bool:
    return v if isinstance(v, bool) else str(v).strip().lower() in ("1", "true", "yes", "on")


def saytap_task(interface: str, commands: str = "basic", closed_loop: bool = False, structured: bool = False,
                sim_seconds: float = 10.0, dynamics: str = "nominal", controller: str | None = None) -> Task:
    """The task of one interface (what ``inspect eval saytap_eval/<interface>`` builds)."""
    iface = get_interface(interface)
    commands = _spec(commands)
    chosen = select(commands)
    samples = [Sample(input=render(interface, c.text), target=c.text, id=c.id,
                      metadata={"interface": interface, "command": c.id, "kind": c.kind, "text": c.text,
                                "checker": c.checker})
               for c in chosen]
    scorers = [saytap_checker(interface)]
    if _bool(closed_loop):
        from saytap_eval.sim.dynamics import check_dynamics

        check_dynamics(dynamics)  # a bad preset fails before any sample is sent
        scorers.append(saytap_closed_loop(interface, float(sim_seconds), dynamics, controller or None))
    config = GenerateConfig()
    if _bool(structured):
        rf = response_format(iface)
        if rf is None:
            raise ValueError(f"interface {interface!r} has no JSON schema: structured=true sends none")
        js = rf["json_schema"]
        config = GenerateConfig(response_schema=ResponseSchema(name=js["name"], strict=js.get("strict"),
                                                               json_schema=JSONSchema.model_validate(js["schema"])))
    return Task(dataset=MemoryDataset(samples, name=f"saytap-{commands}"), solver=generate(), scorer=scorers,
                config=config, version=TASK_VERSION, name=interface,
                metadata={"saytap": {"interface": interface, "commands": [c.id for c in chosen],
                                     "structured": _bool(structured)}})


def _registry_name(interface: str) -> str:
    """The name to give ``task()`` so inspect registers ``saytap_eval/<interface>``.

    inspect prefixes the package it detects for a task's module; it does not detect one when the
    import resolves to a source checkout whose ``*.egg-info`` shadows the editable install (``python
    -m pytest`` from the repository root), and then the task would be plain ``<interface>``.
    """
    try:
        from inspect_ai._util.package import get_installed_package_name

        detected = get_installed_package_name(_registry_name)
    except Exception:  # an inspect without this helper: it prefixes as documented
        detected = PACKAGE
    return interface if detected == PACKAGE else f"{PACKAGE}/{interface}"


def _register(interface: str):
    def factory(commands: str = "basic", closed_loop: bool = False, structured: bool = False,
                sim_seconds: float = 10.0, dynamics: str = "nominal", controller: str | None = None) -> Task:
        return saytap_task(interface, commands, closed_loop, structured, sim_seconds, dynamics, controller)

    factory.__name__ = factory.__qualname__ = interface
    factory.__doc__ = f"SayTap, interface {interface!r}: {get_interface(interface).title}"
    return task(name=_registry_name(interface))(factory)


TASKS = {name: _register(name) for name in interface_names()}
"""interface -> its task (``saytap_eval/<interface>`` in inspect): the built-ins and any plugin's."""
globals().update(TASKS)
