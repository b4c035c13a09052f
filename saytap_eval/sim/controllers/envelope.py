"""A learned controller's envelope: the kinds of template it declines to walk, read from its own falls.

A student distilled from the reference falls far more often than its teacher on a few kinds of
template (``bench/RESULTS.md``, "Where the students fall on the training draws"). A controller
that knows where it fails can stand instead: a declined template is walked as a stand (all feet
down, 0 m/s, ``stand_for``), the trial's closed-loop record says ``declined`` with the cell, and the
summary and cards count declines apart from falls and realized trials (a declined trial is neither).

Cells are what a controller can see in a template (:func:`cell`): the commanded speed band, whether
the cycle has a flight (a column with no foot down) and its shape (``pronk``: the four feet in step;
``3legs``: one foot never down; ``2legs``: two or more never down, which no training draw has;
``other``).

The envelope is ``envelope.json`` beside the weights, written by
``python -m saytap_eval.sim.benchmark.envelope`` from the controller's own falls on training draws,
never by hand. A template is declined on either of two grounds:

- its cell's falls: the 95% Wilson lower bound of the cell's fall share is above ``fall_bound``
  (issue 20's goal: falls <= 2%), so the falls show, with confidence, more than the goal allows;
- no evidence: its cell holds no training draw, or its cycle length T is outside the draws'
  (``t_range``). The draws are all the controller was shown; what they never hold is untested,
  and a stand is the safe answer to it (schema 2, 2026-12-24);
- optionally, novelty (``novelty.py``): the template is farther from every training draw of its
  speed band than ``novelty_threshold`` (a quantile of the same distance for new draws, set by
  the writer's ``--novelty-quantile``; the file holds the draws it is measured against).

The file names the weights' sha256; it is refused for other weights, and a declined list that does
not follow from its counts is refused as edited.

Imports: numpy and the language core only.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import NamedTuple

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.language.constants import VELOCITIES
from saytap_eval.language.template import Template
from saytap_eval.sim.controllers import novelty as N

FILE = "envelope.json"
SCHEMA_VERSION = 2  # 2: the 2legs shape, t_range, unseen cells declined, an optional novelty entry
SPEEDS = tuple(sorted({abs(v) for v in VELOCITIES}))  # the bands: the training draws' speeds (0, 0.5, 1 m/s)
SHAPES = ("pronk", "3legs", "2legs", "other")


class EnvelopeError(UsageError):
    """An ``envelope.json`` that cannot be used (exit 2; the message names the file)."""


class Cell(NamedTuple):
    """What a controller sees in a template: speed band (m/s), a flight in the cycle, its shape."""

    speed: float
    flight: bool
    shape: str

    @property
    def name(self) -> str:
        return f"{self.speed:g} m/s, {'flight' if self.flight else 'no flight'}, {self.shape}"


def speed_band(velocity: float) -> float:
    """|v| to the nearest training speed (``VELOCITIES``); faster than the fastest is the fastest's band."""
    s = abs(float(velocity))
    return min(SPEEDS, key=lambda b: (abs(b - s), -b))  # a tie goes to the faster band


def cell(pattern, velocity: float) -> Cell:
    """The cell of a template's pattern (4 x T, 1 = foot down) and velocity."""
    p = np.asarray(pattern, dtype=bool)
    never = int((~p.any(axis=1)).sum())  # feet never down in the cycle
    shape = "pronk" if (p == p[0]).all() else "2legs" if never >= 2 else "3legs" if never else "other"
    return Cell(speed_band(velocity), bool((~p.any(axis=0)).any()), shape)


def stand_for(template: Template) -> Template:
    """What a declined template is walked as: all feet down for its cycle length, 0 m/s."""
    return Template(np.ones((4, template.T), dtype=np.uint8), 0.0)


GROUNDS = ("falls", "unseen", "length", "novelty")
"""Why a template is declined: its cell's falls, no training draw in its cell, its T outside the
draws', or its distance from every draw."""


class Decline(str):
    """Why a template is declined: the reason as a run's records show it (a ``str``), carrying its
    ground (one of ``GROUNDS``), so the records can say the ground without parsing the text."""

    ground: str

    def __new__(cls, reason: str, ground: str) -> Decline:
        if ground not in GROUNDS:
            raise ValueError(f"ground {ground!r}: one of {', '.join(GROUNDS)}")
        self = super().__new__(cls, reason)
        self.ground = ground
        return self

    def __getnewargs__(self) -> tuple[str, str]:  # pickled (worker processes) with its ground
        return str(self), self.ground


def kind(reason: str, ground: str | None) -> str:
    """A decline's reason without its numbers (the cell and the ground), to count reasons by kind:
    ``("1 m/s, no flight, other: 0.281 from every training draw (over 0.083)", "novelty")`` ->
    ``"1 m/s, no flight, other: far from every training draw"``; without a ground (a record from
    before ``sim.declined_ground``), the reason as it is."""
    head = reason.partition(": ")[0]
    return {"novelty": f"{head}: far from every training draw", "length": f"{head}: T outside the draws'"}.get(
        ground, reason)


def wilson_lower(falls: int, draws: int, z: float = 1.96) -> float:
    """The Wilson score interval's lower bound of a share ``falls / draws`` (0 for no draws)."""
    if draws <= 0:
        return 0.0
    p = falls / draws
    centre = p + z * z / (2 * draws)
    spread = z * math.sqrt(p * (1 - p) / draws + z * z / (4 * draws * draws))
    return max(0.0, (centre - spread) / (1 + z * z / draws))


def declined_by_rule(counts: dict[Cell, tuple[int, int]], fall_bound: float, z: float = 1.96) -> frozenset[Cell]:
    """The cells whose fall share's Wilson lower bound is above ``fall_bound``."""
    return frozenset(c for c, (f, n) in counts.items() if wilson_lower(f, n, z) > fall_bound)


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@dataclass(frozen=True)
class Envelope:
    """The cells a controller declines and the counts they follow from.

    Attributes:
        counts: cell -> (falls, draws) on the training draws the envelope was read from.
        fall_bound: a cell is declined when its falls' Wilson lower bound (``z``) is above this share.
        z: the interval's normal quantile (1.96: 95%).
        weights_sha256: the weights file the counts were measured with.
        source: how the counts were made (draws, seeds, seconds, dynamics, command), for the reader.
        check: the same controller on held-out draws, without and with the envelope (for the reader).
        t_range: the draws' shortest and longest cycle (steps); a template outside it is declined.
            None: the lengths of the draws are unknown, and no template is declined for its length.
        novelty_threshold: a template farther than this from every draw of ``novelty_draws`` of its
            speed band is declined (``novelty.nearest``); None: no template is declined for it.
        novelty_draws: (speed band, packed grid) of each training draw the distance is measured to.
    """

    counts: dict
    fall_bound: float = 0.02
    z: float = 1.96
    weights_sha256: str = ""
    source: dict = field(default_factory=dict)
    check: dict = field(default_factory=dict)
    t_range: tuple[int, int] | None = None
    novelty_threshold: float | None = None
    novelty_draws: tuple = ()

    def __post_init__(self):
        if self.novelty_threshold is not None and not self.novelty_draws:
            raise ValueError("a novelty threshold needs the draws it is measured against (novelty_draws)")

    @cached_property
    def _novelty_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The stored draws as (D, 4, BINS) grids and (D,) bands, unpacked once."""
        return (np.stack([N.unpack(g) for _, g in self.novelty_draws]),
                np.array([b for b, _ in self.novelty_draws], dtype=float))

    def distance(self, template: Template) -> float:
        """``template``'s distance to the nearest stored draw of its speed band (``novelty.nearest``)."""
        grids, bands = self._novelty_arrays
        return N.nearest(template, grids, bands, speed_band(template.velocity))

    @cached_property
    def declined(self) -> frozenset[Cell]:
        """The cells the rule declines (computed once: ``declines`` asks for every template)."""
        return declined_by_rule(self.counts, self.fall_bound, self.z)

    def declines(self, template: Template) -> Decline | None:
        """Why ``template`` is declined (its cell's name, and the ground when it is not the cell's
        falls; ``Decline.ground`` names it), else None."""
        c = cell(template.pattern, template.velocity)
        if c in self.declined:
            return Decline(c.name, "falls")
        if c not in self.counts:
            return Decline(f"{c.name}: no training draw", "unseen")
        lo, hi = self.t_range or (0, math.inf)
        if not lo <= template.T <= hi:
            return Decline(f"{c.name}: T {template.T} outside the draws' {lo}-{hi}", "length")
        if self.novelty_threshold is not None:
            d = self.distance(template)
            if d > self.novelty_threshold:
                return Decline(f"{c.name}: {d:.3f} from every training draw (over {self.novelty_threshold:.3f})",
                               "novelty")
        return None

    def grounds(self) -> dict:
        """The grounds it declines on besides its cells (``MLPPolicy.describe``'s ``declines``), for a
        run's records: whether cells without a draw are declined, the T range, and the novelty
        threshold (None: not used)."""
        return {"schema_version": SCHEMA_VERSION, "unseen_cells": True, "t_range": list(self.t_range) if self.t_range else None,
                "novelty_threshold": self.novelty_threshold}

    def as_dict(self) -> dict:
        rule = {"fall_bound": self.fall_bound, "z": self.z, "t_range": list(self.t_range) if self.t_range else None}
        return {"schema_version": SCHEMA_VERSION, "rule": rule,
                "weights_sha256": self.weights_sha256,
                "declined": sorted(c.name for c in self.declined),
                "counts": [{"speed": c.speed, "flight": c.flight, "shape": c.shape, "falls": f, "draws": n}
                           for c, (f, n) in sorted(self.counts.items())],
                "novelty": None if self.novelty_threshold is None else {
                    "threshold": self.novelty_threshold, "bins": N.BINS,
                    "draws": [[b, g] for b, g in self.novelty_draws]},
                "source": self.source, "check": self.check}

    def write(self, folder: Path) -> Path:
        path = Path(folder) / FILE
        path.write_text(json.dumps(self.as_dict(), indent=1) + "\n")
        return path


def from_dict(d: dict, where: str = FILE) -> Envelope:
    """An envelope from its JSON body; anything malformed is one EnvelopeError naming ``where``."""
    if not isinstance(d, dict):
        raise EnvelopeError(f"{where}: not an envelope (expected a JSON object)")
    version = d.get("schema_version")
    if version == 1:  # its counts cannot be read as today's cells
        raise EnvelopeError(f"{where}: schema_version 1 (its 3legs cells hold two feet never down, and it has no "
                            f"T range); write it again with `python -m saytap_eval.sim.benchmark.envelope`")
    if version != SCHEMA_VERSION:
        raise EnvelopeError(f"{where}: schema_version {version!r}; this version reads {SCHEMA_VERSION}")
    try:
        rule = d["rule"]
        counts = {}
        for row in d["counts"]:
            c = Cell(float(row["speed"]), bool(row["flight"]), str(row["shape"]))
            f, n = int(row["falls"]), int(row["draws"])
            if c.speed not in SPEEDS or c.shape not in SHAPES or not 0 <= f <= n or c in counts:
                raise ValueError(f"bad or repeated cell {row!r}")
            counts[c] = (f, n)
        t_range = rule["t_range"]
        if t_range is not None:
            lo, hi = (int(x) for x in t_range)
            if not 1 <= lo <= hi:
                raise ValueError(f"t_range must be two lengths, shortest first, found {t_range!r}")
            t_range = (lo, hi)
        threshold, draws = _novelty(d.get("novelty"))
        env = Envelope(counts, float(rule["fall_bound"]), float(rule["z"]), str(d["weights_sha256"]),
                       dict(d.get("source") or {}), dict(d.get("check") or {}), t_range, threshold, draws)
        if draws:
            _ = env._novelty_arrays  # unpacked once, here: a malformed grid is this file's error, not a run's
    except (KeyError, TypeError, ValueError) as exc:
        raise EnvelopeError(f"{where}: malformed envelope ({type(exc).__name__}: {exc})") from None
    if not 0 < env.fall_bound < 1 or env.z <= 0:
        raise EnvelopeError(f"{where}: rule fall_bound must be in (0, 1) and z > 0, found {rule!r}")
    if sorted(d.get("declined") or []) != sorted(c.name for c in env.declined):
        raise EnvelopeError(f"{where}: its declined cells do not follow from its counts and rule "
                            "(edited by hand? write it with `python -m saytap_eval.sim.benchmark.envelope`)")
    return env


def _novelty(body) -> tuple[float | None, tuple]:
    """The novelty threshold and draws of a file's ``novelty`` entry (None: none); ValueError if malformed."""
    if body is None:
        return None, ()
    if int(body["bins"]) != N.BINS:
        raise ValueError(f"novelty grids of {body['bins']} bins; this version measures {N.BINS}")
    threshold = float(body["threshold"])
    draws = tuple((float(b), str(g)) for b, g in body["draws"])
    if not 0 <= threshold < 1 or not draws or any(b not in SPEEDS for b, _ in draws):
        raise ValueError("novelty needs a threshold in [0, 1) and draws of the training speeds")
    return threshold, draws


def read(path: Path, weights: Path | None = None) -> Envelope:
    """Read ``path``; with ``weights``, refuse an envelope measured with other weights."""
    try:
        body = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise EnvelopeError(f"{path}: cannot be read as JSON ({exc})") from None
    env = from_dict(body, str(path))
    if weights is not None and env.weights_sha256 != sha256(weights):
        raise EnvelopeError(f"{path}: measured with other weights than {weights} (sha256 differs); "
                            "write it again for these weights")
    return env


def beside(weights: Path) -> Envelope | None:
    """The envelope next to a weights file, or None when there is none."""
    path = Path(weights).with_name(FILE)
    return read(path, weights) if path.is_file() else None
