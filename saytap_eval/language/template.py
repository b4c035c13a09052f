"""The contact pattern template: a 4 x T grid of 0/1 plus a forward velocity (paper Sec. 3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from saytap_eval.language.constants import MAX_T, SAYTAP_FOOT_ORDER, WINDOW


class TemplateError(ValueError):
    """A grid that is not a valid contact pattern template."""


@dataclass(frozen=True)
class Template:
    """A validated contact pattern template.

    Rows are feet in SayTap order (FL, FR, RL, RR); 1 is foot on the ground, 0 in the air;
    columns are control steps at 50 Hz. The template repeats cyclically.

    Attributes:
        pattern: uint8 array of shape (4, T), 1 <= T <= 200, values in {0, 1}.
        velocity: desired forward velocity in m/s.
    """

    pattern: np.ndarray = field(repr=False)
    velocity: float = 0.0

    def __post_init__(self) -> None:
        arr = np.asarray(self.pattern)
        if arr.ndim != 2 or arr.shape[0] != 4:
            raise TemplateError(f"a template has 4 rows (FL, FR, RL, RR); got shape {arr.shape}")
        if not 1 <= arr.shape[1] <= MAX_T:
            raise TemplateError(f"template length T must be in [1, {MAX_T}]; got {arr.shape[1]}")
        if not np.isin(arr, (0, 1)).all():
            raise TemplateError("template entries must be 0 or 1")
        if not np.isfinite(self.velocity):
            raise TemplateError(f"velocity must be finite; got {self.velocity}")
        arr = arr.astype(np.uint8)
        arr.setflags(write=False)
        object.__setattr__(self, "pattern", arr)
        object.__setattr__(self, "velocity", float(self.velocity))

    @classmethod
    def from_rows(cls, rows: list[str] | tuple[str, ...], velocity: float = 0.0) -> Template:
        """Build from four strings of '0'/'1' in FL, FR, RL, RR order."""
        if len(rows) != 4:
            raise TemplateError(f"expected 4 rows, got {len(rows)}")
        lengths = {len(r) for r in rows}
        if len(lengths) != 1:
            raise TemplateError(f"rows have unequal lengths {[len(r) for r in rows]}")
        bad = {c for r in rows for c in r} - {"0", "1"}
        if bad:
            raise TemplateError(f"rows may hold only 0 and 1; found {sorted(bad)}")
        return cls(np.array([[int(c) for c in r] for r in rows], dtype=np.uint8), velocity)

    @property
    def T(self) -> int:
        return int(self.pattern.shape[1])

    def rows(self) -> list[str]:
        """The four rows as strings, FL, FR, RL, RR."""
        return ["".join(str(int(b)) for b in row) for row in self.pattern]

    def row(self, foot: str) -> np.ndarray:
        return self.pattern[SAYTAP_FOOT_ORDER.index(foot)]

    def window(self, t: int, size: int = WINDOW) -> np.ndarray:
        """Desired contacts of steps t+1 .. t+size, taken cyclically (paper Sec. 3)."""
        idx = (np.arange(t + 1, t + 1 + size)) % self.T
        return self.pattern[:, idx]

    def contact_at(self, t: int) -> np.ndarray:
        return self.pattern[:, t % self.T]

    def as_dict(self) -> dict:
        return {"velocity": self.velocity, "template": self.rows()}

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Template)
            and self.velocity == other.velocity
            and self.pattern.shape == other.pattern.shape
            and bool((self.pattern == other.pattern).all())
        )

    def __hash__(self) -> int:
        return hash((self.velocity, tuple(self.rows())))
