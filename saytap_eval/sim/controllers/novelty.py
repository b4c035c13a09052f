"""How far a template is from every training draw: the envelope's third ground to decline (issue 20).

An envelope's cells (``envelope.py``) are coarse: a language model's answer can sit in a cell the
training draws cover and still be unlike any of them (a 9-step flight of all four feet in a
17-step stance, two feet sharing one short stance). :func:`nearest` measures that directly. Both
patterns are cut to their shortest exact period (a template that writes two strides per cycle,
as SayTap's answers often do, is the gait of one stride), resampled to ``BINS`` phase bins (the
cycle, whatever its T, as shares of it), the query is tried at every cyclic shift (where a cycle
starts is arbitrary), and the distance is the share of the 4 x ``BINS`` cells that differ, to the
nearest draw of the same speed band: 0 for a draw's own pattern at any phase or repetition, 1 when
no draw has its band.

Draws are stored as ``BINS``-bin grids packed into hex strings (4 x 48 bits: 48 characters), so an
``envelope.json`` holds the draws its threshold was measured against and reads them back exactly.

Imports: numpy and the language core only.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.template import Template

BINS = 48


def period(pattern) -> np.ndarray:
    """The pattern's shortest exact period: its first P columns, for the least P dividing T that the
    pattern repeats after (T itself when none)."""
    p = np.asarray(pattern, dtype=bool)
    T = p.shape[1]
    P = next(P for P in range(1, T + 1) if T % P == 0 and (np.roll(p, P, axis=1) == p).all())
    return p[:, :P]


def grid(pattern) -> np.ndarray:
    """(4, BINS) bool: the pattern (4 x T, 1 = foot down) at BINS evenly spaced phases of its shortest period."""
    p = period(pattern)
    return p[:, np.arange(BINS) * p.shape[1] // BINS]


def pack(g: np.ndarray) -> str:
    """A (4, BINS) grid as hex (row-major bits)."""
    return np.packbits(np.asarray(g, dtype=bool).ravel()).tobytes().hex()


def unpack(text: str) -> np.ndarray:
    """The (4, BINS) grid ``pack`` wrote; ValueError for anything else."""
    raw = np.frombuffer(bytes.fromhex(text), dtype=np.uint8)
    if raw.size * 8 != 4 * BINS:
        raise ValueError(f"a packed grid is {4 * BINS // 4} hex characters, found {len(text)}")
    return np.unpackbits(raw).astype(bool).reshape(4, BINS)


def nearest(template: Template, grids: np.ndarray, bands: np.ndarray, band: float) -> float:
    """The share of cells that differ between ``template`` at its best cyclic shift and the nearest of
    ``grids`` (D, 4, BINS) whose ``bands`` (D,) equal ``band``; 1.0 when none does."""
    pool = grids[bands == band]
    if not len(pool):
        return 1.0
    q = grid(template.pattern)
    shifted = np.stack([np.roll(q, s, axis=1) for s in range(BINS)])  # (BINS, 4, BINS)
    return float((shifted[:, None] != pool[None]).mean(axis=(2, 3)).min())
