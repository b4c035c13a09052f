"""Extensions from other installed packages, through entry points (one group per extension point).

Groups:
- ``saytap_eval.interfaces``: the entry point names an :class:`saytap_eval.interfaces.Interface`
  object; it is registered under its own ``name`` (which must equal the entry point's name),
  after the built-in interfaces, in entry-point name order.
- ``saytap_eval.checkers``: the entry point names a checker function ``(template, **params) ->
  Verdict``; it is registered under the entry point's name.
- ``saytap_eval.providers``: the entry point names a provider factory; the provider registry
  (saytap_eval/harness/providers.py) calls :func:`load` with this group and decides how to use it.

A plugin is loaded once per process, the first time its registry is asked for names. A plugin
that fails to import, names the wrong kind of object or clashes with a registered name stops
with a :class:`PluginError` naming the entry point and its distribution, never a traceback from
deep inside the toolkit. ``pyproject.toml`` of a plugin package::

    [project.entry-points."saytap_eval.interfaces"]
    toy = "saytap_toy:INTERFACE"
"""

from __future__ import annotations

import sys
import threading
from dataclasses import dataclass
from importlib import metadata
from typing import Any

GROUPS = ("saytap_eval.interfaces", "saytap_eval.checkers", "saytap_eval.providers")


class PluginError(Exception):
    """An installed plugin could not be loaded; the message names it and says why."""


@dataclass(frozen=True)
class Plugin:
    """One loaded entry point: its group, name, the object it names and where it came from."""

    group: str
    name: str
    value: str
    dist: str
    version: str
    obj: Any

    @property
    def origin(self) -> str:
        return f"{self.dist} {self.version}"


_lock = threading.RLock()
_loaded: dict[str, dict[str, Plugin]] = {}
_loading: set[str] = set()
_registered: set[str] = set()  # groups whose plugins are in their registry


def _dist(ep: metadata.EntryPoint) -> tuple[str, str]:
    d = getattr(ep, "dist", None)
    return (d.metadata["Name"], d.version) if d is not None else ("?", "?")


def load(group: str) -> dict[str, Plugin]:
    """Every entry point of ``group``, loaded (cached), in name order."""
    if group not in GROUPS:
        raise ValueError(f"unknown plugin group {group!r}; groups: {', '.join(GROUPS)}")
    with _lock:
        if group in _loaded or group in _loading:
            return _loaded.get(group, {})
        _loading.add(group)
        try:
            out: dict[str, Plugin] = {}
            eps = sorted(metadata.entry_points(group=group), key=lambda e: e.name)
            for ep in eps:
                dist, version = _dist(ep)
                if ep.name in out:
                    continue  # the same distribution found twice on sys.path: the first wins, as for imports
                try:
                    obj = ep.load()
                except Exception as exc:
                    raise PluginError(f"plugin {ep.name!r} ({group}, from {dist} {version}) failed to load "
                                      f"{ep.value}: {type(exc).__name__}: {exc}") from None
                out[ep.name] = Plugin(group, ep.name, ep.value, dist, version, obj)
            _loaded[group] = out
            return out
        finally:
            _loading.discard(group)


def load_interfaces() -> dict[str, Plugin]:
    """Register the interface plugins (idempotent)."""
    from . import interfaces

    with _lock:
        if "saytap_eval.interfaces" in _registered or "saytap_eval.interfaces" in _loading:
            return _loaded.get("saytap_eval.interfaces", {})
        plugins = load("saytap_eval.interfaces")
        _registered.add("saytap_eval.interfaces")  # set first: a failure below is reported once, not on every lookup
        for p in plugins.values():
            iface = p.obj
            if not isinstance(iface, interfaces.Interface):
                _fail(p, f"names a {type(iface).__name__}, not a saytap_eval.interfaces.Interface")
            if iface.name != p.name:
                _fail(p, f"names the interface {iface.name!r}; the entry point must carry the same name")
            if interfaces._REGISTRY.get(p.name) is iface:
                continue  # the plugin module registered itself on import
            if p.name in interfaces._REGISTRY:
                _fail(p, "clashes with an interface that is already registered")
            interfaces._REGISTRY[p.name] = iface
        return plugins


def load_checkers() -> dict[str, Plugin]:
    """Register the checker plugins (idempotent)."""
    from . import checkers

    with _lock:
        if "saytap_eval.checkers" in _registered or "saytap_eval.checkers" in _loading:
            return _loaded.get("saytap_eval.checkers", {})
        plugins = load("saytap_eval.checkers")
        _registered.add("saytap_eval.checkers")  # set first: a failure below is reported once, not on every lookup
        for p in plugins.values():
            if not callable(p.obj):
                _fail(p, f"names a {type(p.obj).__name__}, not a checker function")
            if checkers._REGISTRY.get(p.name) is p.obj:
                continue
            if p.name in checkers._REGISTRY:
                _fail(p, "clashes with a checker that is already registered")
            checkers._REGISTRY[p.name] = p.obj
        return plugins


def origin(group: str, name: str) -> str | None:
    """``"<distribution> <version>"`` of a loaded plugin, or None for a built-in."""
    p = _loaded.get(group, {}).get(name)
    return p.origin if p else None


def reset() -> None:
    """Forget loaded plugins and unregister what they added (tests install and remove plugins)."""
    from . import checkers, interfaces

    with _lock:
        for name, p in _loaded.pop("saytap_eval.interfaces", {}).items():
            if interfaces._REGISTRY.get(name) is p.obj:
                del interfaces._REGISTRY[name]
        for name, p in _loaded.pop("saytap_eval.checkers", {}).items():
            if checkers._REGISTRY.get(name) is p.obj:
                del checkers._REGISTRY[name]
        providers = sys.modules.get("saytap_eval.harness.providers")  # not imported here: layers point one way
        if providers is not None:
            for name, p in _loaded.get("saytap_eval.providers", {}).items():
                if providers._REGISTRY.get(name) is p.obj:
                    del providers._REGISTRY[name]
            providers._plugins_loaded = False
        _loaded.clear()
        _registered.clear()
        from . import prompts

        prompts._env.cache_clear()


def _fail(p: Plugin, why: str) -> None:
    raise PluginError(f"plugin {p.name!r} ({p.group}, from {p.origin}, {p.value}) {why}")
