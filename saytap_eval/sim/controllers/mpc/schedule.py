"""The contact schedule of a tiled template, as the controller previews it.

Phase convention (the environment's, ``A1Env.step`` and ``metrics.desired_series``): control step
k (0-based) realizes column (k + 1) mod T, i.e. the contact read at the END of step k should equal
that column. The MPC horizon at step k is columns (k + 1 + j) mod T, j = 0..N-1.
Rows are in Menagerie order (FR, FL, RR, RL) inside this package.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import saytap_to_menagerie
from saytap_eval.language.template import Template


def limit_flights(pattern: np.ndarray, max_flight: int, pronks: bool = False) -> np.ndarray:
    """``pattern`` (4, T) with every flight phase (no foot down) that lands on fewer than four feet
    cut to ``max_flight`` columns.

    From the ``max_flight``-th column of such a flight on, all four feet are down: the jump is
    lower and the landing is shared by four legs instead of the two of a bound's front pair (which
    at 160 N each did not stop a 0.2 s flight's fall, pitched nose-down by the rear pair's push).
    A pronk's flight (all four land together) is left as it is, as is a pattern that is all
    flight; ``max_flight`` 0 changes nothing. ``pronks`` cuts a pronk's flights too (a what-if of
    ``bench/replay_falls.py``; the controller leaves them).
    """
    out = np.array(pattern, dtype=np.uint8)
    T = out.shape[1]
    flight = ~out.any(axis=0)
    if max_flight <= 0 or not flight.any() or flight.all():
        return out
    for end in np.flatnonzero(flight & ~np.roll(flight, -1)):  # the last column of each flight
        if out[:, (end + 1) % T].all() and not pronks:
            continue
        start = end
        while flight[(start - 1) % T]:
            start -= 1
        for c in range(start + max_flight, end + 1):
            out[:, c % T] = 1
    return out


class Schedule:
    """Per-leg preview of a cyclic 4 x T contact pattern.

    Args:
        template: the template (SayTap rows); converted to Menagerie order here, once.
        max_flight: flight phases longer than this many columns are cut to it (``limit_flights``;
            ``MPCParams.max_flight``); 0 follows the template as it is.
    """

    def __init__(self, template: Template, max_flight: int = 0):
        self.pattern = limit_flights(saytap_to_menagerie(template.pattern), max_flight)  # (4, T)
        self.T = int(self.pattern.shape[1])
        self.velocity = float(template.velocity)
        self.always_up = ~self.pattern.any(axis=1)
        self.always_down = self.pattern.all(axis=1)
        # For every leg and column: length of the run (stance or swing) the column belongs to, and
        # the column's index inside that run (0 = first column of the run).
        self.run_len = np.zeros((4, self.T), dtype=int)
        self.run_pos = np.zeros((4, self.T), dtype=int)
        for i in range(4):
            row = self.pattern[i]
            if self.always_up[i] or self.always_down[i]:
                self.run_len[i] = self.T
                self.run_pos[i] = np.arange(self.T)
                continue
            start = int(np.flatnonzero(row != np.roll(row, 1))[0])  # a column where a run begins
            c, n = start, 0
            while n < self.T:
                length = 1
                while length < self.T and row[(c + length) % self.T] == row[c % self.T]:
                    length += 1
                for p in range(length):
                    self.run_len[i, (c + p) % self.T] = length
                    self.run_pos[i, (c + p) % self.T] = p
                c, n = c + length, n + length
        # Flight phases (no foot down): per column, time since takeoff and the flight's length.
        flight = ~self.pattern.any(axis=0)
        self.flight_pos = np.zeros(self.T, dtype=int)
        self.flight_len = np.zeros(self.T, dtype=int)
        if flight.any() and not flight.all():
            for c in np.flatnonzero(flight):
                a = 0
                while flight[(c - a - 1) % self.T]:
                    a += 1
                b = 0
                while flight[(c + b + 1) % self.T]:
                    b += 1
                self.flight_pos[c], self.flight_len[c] = a, a + b + 1
        self.max_flight = int(self.flight_len.max())
        # Mean stance duration (steps) per leg, for the Raibert term (swing-only legs: 0).
        self.stance_steps = np.array([self.run_len[i][self.pattern[i] == 1].mean() if self.pattern[i].any() else 0.0
                                      for i in range(4)])

    def column(self, k: int) -> int:
        """The column control step k realizes."""
        return (k + 1) % self.T

    def contact(self, k: int) -> np.ndarray:
        """(4,) bool: desired contact at the end of control step k."""
        return self.pattern[:, self.column(k)].astype(bool)

    def horizon(self, k: int, n: int) -> np.ndarray:
        """(n, 4) bool: desired contacts of the next n steps, k .. k+n-1 (true preview of the tiled template)."""
        cols = (k + 1 + np.arange(n)) % self.T
        return self.pattern[:, cols].T.astype(bool)

    def run(self, leg: int, k: int) -> tuple[int, int]:
        """(index in run, run length) of leg's current stance or swing run at control step k."""
        c = self.column(k)
        return int(self.run_pos[leg, c]), int(self.run_len[leg, c])

    def steps_to_touchdown(self, leg: int, k: int) -> int:
        """Control steps from the start of step k until the leg's next stance column begins (0 if in stance)."""
        pos, length = self.run(leg, k)
        if self.pattern[leg, self.column(k)]:
            return 0
        return length - pos
