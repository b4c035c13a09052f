"""A sweep's grid file (TOML) -> its cells, each a RunConfig and a folder name made from its axes.

::

    [axes]                              # every axis is a list; the cells are their product
    models = ["replay"]                 # <provider>/<name> or replay (the shipped recordings)
    interfaces = ["all"]                # each entry is ONE cell's interfaces: a name, a comma list or all
    answer_formats = ["free"]           # free, structured
    controllers = ["default", "paper"]  # by name (saytap-eval controllers)
    dynamics = ["nominal", "damped"]    # presets (saytap-eval simulate --dynamics list)
    seeds = [0]                         # the closed loop's initial-state seed
    commands = ["1,5,10"]               # each entry is one cell's commands: basic, extended, all, ids
    trials = [5]

    [options]                           # shared by every cell
    sim_seconds = 2.0
    reference = false                   # also walk accepted templates with the reference (mpc)

    [providers.openai]                  # a provider's own options, by field name
    base_url = "http://127.0.0.1:8000/v1"

A missing axis has one value, the run's default. A cell's folder name is made from all its own
axis values (``replay_all_free_paper_damped_s0_1+5+10_t5``), never from the other cells', so a
grid that grows keeps the cells it had.
"""

from __future__ import annotations

import itertools
import re
import tomllib
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from saytap_eval.errors import UsageError, number
from saytap_eval.harness.providers import get_spec
from saytap_eval.harness.providers import names as provider_names
from saytap_eval.harness.recordings import recorded_interfaces
from saytap_eval.language.commands import select
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.runs.config import RunConfig
from saytap_eval.sim.controllers.names import names as controller_names
from saytap_eval.sim.dynamics import check_dynamics

AXES = ("models", "interfaces", "answer_formats", "controllers", "dynamics", "seeds", "commands", "trials")
"""The axes in the order a cell's name lists them."""
AXIS_COLUMN = {"models": "model", "interfaces": "interfaces", "answer_formats": "answer_format",
               "controllers": "controller", "dynamics": "dynamics", "seeds": "seed", "commands": "commands",
               "trials": "trials"}
"""Each axis's column in ``sweep.csv`` (one value per cell)."""
DEFAULT_AXES: dict[str, tuple] = {"models": ("replay",), "interfaces": ("ours",), "answer_formats": ("free",),
                                  "controllers": ("default",), "dynamics": ("nominal",), "seeds": (0,),
                                  "commands": ("all",), "trials": (5,)}
ANSWER_FORMATS = ("free", "structured")
DEFAULT_CONTROLLER = "default"
MAX_CELLS = 10_000
MAX_SIM_SECONDS = 600.0
OPTIONS: dict[str, Any] = {"sim_seconds": 10.0, "simulate": True, "reference": False, "temperature": 0.5,
                           "max_tokens": 256, "concurrency": 4, "reports": True}
"""The shared options and their defaults. ``reference`` is off unless the grid asks (it doubles the
physics); ``reports`` writes each cell's HTML report (the sweep report links to them)."""


@dataclass(frozen=True)
class Cell:
    """One run of the grid.

    Attributes:
        name: the cell's folder name, made from its own axis values.
        axes: axis column (``sweep.csv``) -> value.
        config: the run's configuration.
        provider_options: the given fields of the model's provider options (``[providers.<name>]``).
        report: whether the cell writes its HTML report.
    """

    name: str
    axes: dict[str, Any]
    config: RunConfig
    provider_options: dict[str, Any] = field(default_factory=dict)
    report: bool = True

    def to_dict(self) -> dict:
        """JSON-able, for a worker process or a Ray task (:meth:`from_dict` reads it back)."""
        return {"name": self.name, "axes": dict(self.axes), "config": asdict(self.config),
                "provider_options": dict(self.provider_options), "report": self.report}

    @classmethod
    def from_dict(cls, d: dict) -> Cell:
        cfg = dict(d["config"])
        cfg["interfaces"], cfg["commands"] = tuple(cfg["interfaces"]), tuple(cfg["commands"])
        return cls(d["name"], dict(d["axes"]), RunConfig(**cfg), dict(d.get("provider_options") or {}),
                   bool(d.get("report", True)))

    def options(self) -> Any:
        """The provider's options object (its defaults, overridden by the grid's ``[providers.<name>]``)."""
        return get_spec(self.config.provider).options(**self.provider_options)


@dataclass(frozen=True)
class Grid:
    """A parsed grid file: the axes' values, the shared options and the providers' options."""

    axes: dict[str, tuple]
    options: dict[str, Any]
    providers: dict[str, dict[str, Any]]
    source: str = "<grid>"

    def varying(self) -> list[str]:
        """The axes (sweep.csv columns) with more than one value."""
        return [AXIS_COLUMN[a] for a in AXES if len(self.axes[a]) > 1]

    def to_dict(self) -> dict:
        return {"source": self.source, "axes": {k: list(v) for k, v in self.axes.items()},
                "options": dict(self.options), "providers": {k: dict(v) for k, v in self.providers.items()}}


def slug(value: Any) -> str:
    """A value as part of a folder name: ``/`` -> ``-``, ``,`` -> ``+``, anything odd -> ``-``."""
    text = str(value).strip().replace("/", "-").replace(",", "+").replace(" ", "")
    return re.sub(r"[^A-Za-z0-9._+-]", "-", text) or "-"


def load_grid(path: str | Path) -> Grid:
    """Read and check a grid file; every problem is one UsageError naming the file and the key."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"grid file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"grid file {path}: cannot be read ({exc})") from None
    try:
        body = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"grid file {path}: not TOML ({exc})") from None
    return parse_grid(body, str(path))


def parse_grid(body: dict, source: str = "<grid>") -> Grid:
    """A grid from its TOML body (a dict), checked."""
    def bad(msg: str) -> UsageError:
        return UsageError(f"grid {source}: {msg}")

    unknown = sorted(set(body) - {"axes", "options", "providers"})
    if unknown:
        raise bad(f"unknown section {unknown[0]!r}; a grid has [axes], [options] and [providers.<name>]")
    axes_in = body.get("axes", {})
    if not isinstance(axes_in, dict):
        raise bad("[axes] must be a table")
    unknown = sorted(set(axes_in) - set(AXES))
    if unknown:
        raise bad(f"unknown axis {unknown[0]!r}; the axes are {', '.join(AXES)}")
    axes: dict[str, tuple] = {}
    for a in AXES:
        v = axes_in.get(a, list(DEFAULT_AXES[a]))
        if not isinstance(v, list) or not v:
            raise bad(f"axes.{a} must be a non-empty list, e.g. {a} = {list(DEFAULT_AXES[a])!r}")
        axes[a] = tuple(_axis_value(a, x, bad) for x in v)
        if len(set(map(slug, axes[a]))) != len(axes[a]):
            raise bad(f"axes.{a} names a value twice: {list(axes[a])!r}")
    opts_in = body.get("options", {})
    if not isinstance(opts_in, dict):
        raise bad("[options] must be a table")
    unknown = sorted(set(opts_in) - set(OPTIONS))
    if unknown:
        raise bad(f"unknown option {unknown[0]!r}; the options are {', '.join(OPTIONS)}")
    options = dict(OPTIONS, **opts_in)
    for k in ("simulate", "reference", "reports"):
        if not isinstance(options[k], bool):
            raise bad(f"options.{k} must be true or false")
    try:
        options["sim_seconds"] = number(options["sim_seconds"], "options.sim_seconds", 0, MAX_SIM_SECONDS, lo_open=True)
        options["temperature"] = number(options["temperature"], "options.temperature", 0, 2)
        options["max_tokens"] = number(options["max_tokens"], "options.max_tokens", 1, 32768, integer=True)
        options["concurrency"] = number(options["concurrency"], "options.concurrency", 1, 256, integer=True)
    except UsageError as exc:
        raise bad(str(exc)) from None
    providers_in = body.get("providers", {})
    if not isinstance(providers_in, dict) or not all(isinstance(v, dict) for v in providers_in.values()):
        raise bad("[providers.<name>] must be tables of that provider's options")
    providers: dict[str, dict[str, Any]] = {}
    for name, given in providers_in.items():
        if name not in provider_names():
            raise bad(f"[providers.{name}]: unknown provider; registered: {', '.join(provider_names())}")
        known = [f.name for f in fields(get_spec(name).options)]
        extra = sorted(set(given) - set(known))
        if extra:
            raise bad(f"[providers.{name}]: unknown option {extra[0]!r}; its options are {', '.join(known) or 'none'}")
        providers[name] = dict(given)
    grid = Grid(axes, options, providers, source)
    cells(grid)  # every cell checked now, before any work
    return grid


def _axis_value(axis: str, x: Any, bad) -> Any:
    if axis in ("seeds", "trials"):
        if isinstance(x, bool) or not isinstance(x, int):
            raise bad(f"axes.{axis}: {x!r} is not a whole number")
        lo, hi = (0, 2**31 - 1) if axis == "seeds" else (1, 1000)
        if not lo <= x <= hi:
            raise bad(f"axes.{axis}: {x} must be in [{lo}, {hi}]")
        return x
    if axis == "commands" and isinstance(x, int) and not isinstance(x, bool):
        x = str(x)
    if not isinstance(x, str) or not x.strip():
        raise bad(f"axes.{axis}: {x!r} is not a name")
    x = x.strip()
    if axis == "answer_formats" and x not in ANSWER_FORMATS:
        raise bad(f"axes.answer_formats: {x!r}; use {' or '.join(ANSWER_FORMATS)} (both: list the two)")
    if axis == "controllers" and x not in controller_names():
        raise bad(f"axes.controllers: unknown controller {x!r}; registered: {', '.join(controller_names())}")
    if axis == "dynamics":
        try:
            check_dynamics(x)
        except UsageError as exc:
            raise bad(f"axes.dynamics: {exc}") from None
    if axis == "commands":
        try:
            ids = [c.id for c in select(x)]
        except (KeyError, ValueError) as exc:
            raise bad(f"axes.commands: {exc.args[0]}") from None
        if not ids or len(set(ids)) != len(ids):
            raise bad(f"axes.commands: {x!r} names no command or one twice")
    if axis == "models":
        provider = x.partition("/")[0]
        if provider not in provider_names():
            raise bad(f"axes.models: {x!r}; use <provider>/<name> with a provider of {', '.join(provider_names())}, "
                      "or replay")
    if axis == "interfaces" and x != "all":
        unknown = [i.strip() for i in x.split(",") if i.strip() not in interface_names()]
        if unknown:
            raise bad(f"axes.interfaces: unknown interface {unknown[0]!r}; registered: {', '.join(interface_names())}, "
                      "or all")
    return x


def _interfaces(entry: str, model: str, structured: bool) -> tuple[str, ...]:
    """One cell's interfaces: ``all`` in a replay is the registered ones the set has answers for."""
    if entry != "all":
        return tuple(dict.fromkeys(i.strip() for i in entry.split(",") if i.strip()))
    names = interface_names()
    if model.partition("/")[0] == "replay":
        found = recorded_interfaces(model.partition("/")[2] or None)
        if found is not None:
            names = [i for i in names if i in found[structured]] or names
    return tuple(names)


def cells(grid: Grid) -> list[Cell]:
    """Every cell of the grid, in axis order (the first axis varies slowest)."""
    o = grid.options
    out: list[Cell] = []
    combos = list(itertools.product(*(grid.axes[a] for a in AXES)))
    if len(combos) > MAX_CELLS:
        raise UsageError(f"grid {grid.source}: {len(combos)} cells; at most {MAX_CELLS} (split the grid)")
    for combo in combos:
        v = dict(zip(AXES, combo))
        structured = v["answer_formats"] == "structured"
        cfg = RunConfig(interfaces=_interfaces(v["interfaces"], v["models"], structured),
                        commands=tuple(c.id for c in select(v["commands"])), model=v["models"], trials=v["trials"],
                        temperature=o["temperature"], max_tokens=o["max_tokens"], concurrency=o["concurrency"],
                        simulate=o["simulate"], sim_seconds=o["sim_seconds"], structured=structured,
                        sim_dynamics=v["dynamics"],
                        sim_controller=None if v["controllers"] == DEFAULT_CONTROLLER else v["controllers"],
                        sim_reference=o["reference"], sim_seed=v["seeds"])
        spec = get_spec(cfg.provider)
        if spec.needs_name and not cfg.model_name:
            raise UsageError(f"grid {grid.source}: axes.models: {cfg.model!r}: use {cfg.provider}/<name>")
        given = grid.providers.get(cfg.provider, {})
        try:
            opts = spec.options(**given)
            getattr(opts, "check", lambda: None)()
        except (TypeError, ValueError) as exc:
            raise UsageError(f"grid {grid.source}: [providers.{cfg.provider}]: {exc}") from None
        name = "_".join([slug(v["models"]), slug(v["interfaces"]), v["answer_formats"], slug(v["controllers"]),
                         slug(v["dynamics"]), f"s{v['seeds']}", slug(v["commands"]), f"t{v['trials']}"])
        axes = {AXIS_COLUMN[a]: v[a] for a in AXES}
        out.append(Cell(name, axes, cfg, dict(given), o["reports"]))
    return out
