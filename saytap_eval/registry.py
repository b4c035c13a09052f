"""One generic registry by name, the toolkit's only extension mechanism.

Each extension point is a :class:`Registry`: interfaces, checkers, providers, dynamics presets and
controllers. A registry holds name -> object; its built-ins register when their module is first
imported (``builtins`` names those modules, loaded lazily on the first lookup), and other installed
packages add entries through the registry's entry-point group, after the built-ins, in entry-point
name order. An unknown name raises :class:`UnknownName` listing the registered names (as MuJoCo
Playground lists its environments).

Groups: ``saytap_eval.interfaces`` (an :class:`~saytap_eval.language.interfaces.Interface`),
``saytap_eval.checkers`` (a checker function ``(template, **params) -> Verdict``, see ``saytap_eval.language.checkers``),
``saytap_eval.providers`` (a :class:`~saytap_eval.harness.providers.ProviderSpec`). A plugin
package's ``pyproject.toml``::

    [project.entry-points."saytap_eval.interfaces"]
    toy = "saytap_toy:INTERFACE"

A plugin that fails to import, names the wrong kind of object or clashes with a registered name
stops with a :class:`PluginError` naming the entry point and its distribution.

Imports: the standard library only (this module sits below every part of the toolkit).
"""

from __future__ import annotations

import importlib
import threading
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Callable, Generic, Iterator, TypeVar

T = TypeVar("T")


class PluginError(Exception):
    """An installed plugin could not be loaded; the message names it and says why."""


class UnknownName(KeyError):
    """A name no registry entry has; the message lists the registered ones."""

    def __str__(self) -> str:  # KeyError would print the message in quotes
        return str(self.args[0])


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
REGISTRIES: dict[str, Registry] = {}
"""Every registry by its kind, for listings (``saytap-eval interfaces``) and :func:`reset`."""
_reset_hooks: list[Callable[[], None]] = []


def _dist(ep: metadata.EntryPoint) -> tuple[str, str]:
    d = getattr(ep, "dist", None)
    return (d.metadata["Name"], d.version) if d is not None else ("?", "?")


def entry_points(group: str) -> dict[str, Plugin]:
    """Every entry point of ``group``, loaded, in name order (the first of a duplicated name wins)."""
    out: dict[str, Plugin] = {}
    for ep in sorted(metadata.entry_points(group=group), key=lambda e: e.name):
        if ep.name in out:
            continue  # the same distribution found twice on sys.path: the first wins, as for imports
        dist, version = _dist(ep)
        try:
            obj = ep.load()
        except Exception as exc:
            raise PluginError(f"plugin {ep.name!r} ({group}, from {dist} {version}) failed to load "
                              f"{ep.value}: {type(exc).__name__}: {exc}") from None
        out[ep.name] = Plugin(group, ep.name, ep.value, dist, version, obj)
    return out


class Registry(Generic[T]):
    """Name -> object for one extension point.

    Args:
        kind: what one entry is called in messages ("interface", "checker", "provider").
        group: the entry-point group plugins use, or None when the point takes no plugins.
        builtins: modules whose import registers the built-in entries, imported on first lookup.
        check: ``obj -> None``, or why an object cannot be registered (plugins and built-ins alike).
        name_of: the name an object carries itself, when it must equal its entry point's name.
    """

    def __init__(self, kind: str, group: str | None = None, builtins: tuple[str, ...] = (),
                 check: Callable[[Any], str | None] | None = None, name_of: Callable[[Any], str] | None = None):
        self.kind, self.group, self.builtins = kind, group, builtins
        self._check, self._name_of = check, name_of
        self._items: dict[str, T] = {}
        self._plugins: dict[str, Plugin] = {}
        self._state = "new"  # new -> loading -> ready
        REGISTRIES[kind] = self

    def register(self, name: str, obj: T) -> T:
        """Add ``obj`` under ``name``; a name registered twice is a programming error."""
        with _lock:
            if name in self._items:
                raise ValueError(f"{self.kind} {name!r} is registered twice")
            self._items[name] = obj
            return obj

    def unregister(self, name: str) -> None:
        """Remove ``name`` (tests register and remove their own entries)."""
        with _lock:
            self._items.pop(name, None)

    def _load(self) -> None:
        with _lock:
            if self._state != "new":
                return
            self._state = "loading"  # a built-in module that looks itself up while importing sees what is there
            try:
                for mod in self.builtins:
                    importlib.import_module(mod)
                if self.group:
                    self._plugins = entry_points(self.group)
                    for p in self._plugins.values():
                        self._add_plugin(p)
            finally:
                self._state = "ready"

    def _add_plugin(self, p: Plugin) -> None:
        why = self._check(p.obj) if self._check else None
        if not why and self._name_of is not None and self._name_of(p.obj) != p.name:
            why = f"names the {self.kind} {self._name_of(p.obj)!r}; the entry point must carry the same name"
        if why:
            raise PluginError(f"plugin {p.name!r} ({p.group}, from {p.origin}, {p.value}) {why}")
        if self._items.get(p.name) is p.obj:
            return  # the plugin module registered itself on import
        if p.name in self._items:
            raise PluginError(f"plugin {p.name!r} ({p.group}, from {p.origin}, {p.value}) clashes with a "
                              f"{self.kind} that is already registered")
        self._items[p.name] = p.obj

    def names(self) -> list[str]:
        """Registered names: the built-ins in their order, then plugins."""
        self._load()
        return list(self._items)

    def get(self, name: str) -> T:
        """The entry registered as ``name``; :class:`UnknownName` lists the registered names."""
        self._load()
        try:
            return self._items[name]
        except KeyError:
            raise UnknownName(f"unknown {self.kind} {name!r}; registered: {', '.join(self._items)}") from None

    def __contains__(self, name: object) -> bool:
        self._load()
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def plugins(self) -> dict[str, Plugin]:
        """The loaded plugins of this registry by name."""
        self._load()
        return dict(self._plugins)

    def origin(self, name: str) -> str | None:
        """``"<distribution> <version>"`` of a plugin entry, or None for a built-in."""
        p = self.plugins().get(name)
        return p.origin if p else None

    def forget_plugins(self) -> None:
        """Unregister what plugins added; the next lookup loads the entry points again."""
        with _lock:
            for name, p in self._plugins.items():
                if self._items.get(name) is p.obj:
                    del self._items[name]
            self._plugins = {}
            if self._state == "ready":
                self._state = "new"


def on_reset(fn: Callable[[], None]) -> None:
    """Call ``fn`` from :func:`reset` (a cache that holds what a plugin brought)."""
    _reset_hooks.append(fn)


def reset() -> None:
    """Forget every registry's plugins (tests install and remove plugins)."""
    with _lock:
        for r in REGISTRIES.values():
            r.forget_plugins()
        for fn in _reset_hooks:
            fn()
