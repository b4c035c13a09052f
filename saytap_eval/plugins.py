"""Extensions from other installed packages, through entry points (one group per extension point).

Groups:
- ``saytap_eval.interfaces``: the entry point names an :class:`saytap_eval.interfaces.Interface`
  object; it is registered under its own ``name`` (which must equal the entry point's name),
  after the built-in interfaces, in entry-point name order.
- ``saytap_eval.checkers``: the entry point names a checker function ``(template, **params) ->
  Verdict``; it is registered under the entry point's name.
- ``saytap_eval.providers``: the entry point names a
  :class:`saytap_eval.harness.providers.ProviderSpec` whose ``name`` equals the entry point's name.

Each extension point's registry calls :func:`register_group` with its own check, so the loading,
clash and error rules are the same for all three.

A plugin is loaded once per process, the first time its registry is asked for names. A plugin
that fails to import, names the wrong kind of object or clashes with a registered name stops
with a :class:`PluginError` naming the entry point and its distribution, never a traceback from
deep inside the toolkit. ``pyproject.toml`` of a plugin package::

    [project.entry-points."saytap_eval.interfaces"]
    toy = "saytap_toy:INTERFACE"
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Callable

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
_registered: dict[str, dict[str, Any]] = {}  # group -> the registry its plugins were added to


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


def register_group(group: str, registry: dict[str, Any], kind: str,
                   check: Callable[[Plugin], str | None]) -> dict[str, Plugin]:
    """Load ``group``'s plugins into ``registry`` under their entry-point names (once; idempotent).

    Args:
        group: one of :data:`GROUPS`.
        registry: the extension point's registry (name -> object); built-ins are already in it.
        kind: what one entry is called in messages ("interface", "checker", "provider").
        check: ``plugin -> None``, or why the named object cannot be registered.

    Raises:
        PluginError: a plugin fails ``check`` or clashes with a registered name.
    """
    with _lock:
        if group in _registered or group in _loading:
            return _loaded.get(group, {})
        plugins = load(group)
        _registered[group] = registry  # set first: a failure below is reported once, not on every lookup
        for p in plugins.values():
            why = check(p)
            if why:
                _fail(p, why)
            if registry.get(p.name) is p.obj:
                continue  # the plugin module registered itself on import
            if p.name in registry:
                _fail(p, f"clashes with a {kind} that is already registered")
            registry[p.name] = p.obj
        return plugins


def load_interfaces() -> dict[str, Plugin]:
    """Register the interface plugins (idempotent)."""
    from . import interfaces

    def check(p: Plugin) -> str | None:
        if not isinstance(p.obj, interfaces.Interface):
            return f"names a {type(p.obj).__name__}, not a saytap_eval.interfaces.Interface"
        if p.obj.name != p.name:
            return f"names the interface {p.obj.name!r}; the entry point must carry the same name"
        return None

    return register_group("saytap_eval.interfaces", interfaces._REGISTRY, "interface", check)


def load_checkers() -> dict[str, Plugin]:
    """Register the checker plugins (idempotent)."""
    from . import checkers

    def check(p: Plugin) -> str | None:
        return None if callable(p.obj) else f"names a {type(p.obj).__name__}, not a checker function"

    return register_group("saytap_eval.checkers", checkers._REGISTRY, "checker", check)


def origin(group: str, name: str) -> str | None:
    """``"<distribution> <version>"`` of a loaded plugin, or None for a built-in."""
    p = _loaded.get(group, {}).get(name)
    return p.origin if p else None


def reset() -> None:
    """Forget loaded plugins and unregister what they added (tests install and remove plugins)."""
    with _lock:
        for group, registry in _registered.items():
            for name, p in _loaded.get(group, {}).items():
                if registry.get(name) is p.obj:
                    del registry[name]
        _loaded.clear()
        _registered.clear()
        from . import prompts

        prompts._env.cache_clear()


def _fail(p: Plugin, why: str) -> None:
    raise PluginError(f"plugin {p.name!r} ({p.group}, from {p.origin}, {p.value}) {why}")
