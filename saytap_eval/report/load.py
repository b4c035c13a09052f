"""Read a run folder back: records, summary, provenance and closed-loop time series."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..harness.run import latest_by_key, read_records


@dataclass
class RunData:
    path: Path
    records: list[dict]
    summary: dict
    config: dict
    series: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        prov = self.config.get("provider", {})
        model = prov.get("model") or self.config.get("identity", {}).get("model", "?")
        return f"{model} ({'replayed' if prov.get('provider') == 'replay' else 'live'})"


def load_run(path: Path) -> RunData:
    path = Path(path)
    if not (path / "summary.json").exists():
        raise FileNotFoundError(f"{path} is not a finished run folder (no summary.json)")
    summary = json.loads((path / "summary.json").read_text())
    records = sorted(latest_by_key(read_records(path / "responses.jsonl")).values(),
                     key=lambda r: (r["interface"], r["command"], r["trial"]))
    series = {}
    npz = path / "sim_series.npz"
    if npz.exists():
        with np.load(npz) as z:
            for j, k in enumerate(z["keys"]):
                series[str(k)] = (z["vx"][j], z["desired"][j], z["realized"][j])
    sim = {}  # per-trial closed-loop results live in scores.csv (responses.jsonl holds the sampling)
    scores = path / "scores.csv"
    if scores.exists():
        import pandas as pd

        df = pd.read_csv(scores)
        if "sim_status" in df:
            for _, row in df[df["sim_status"].notna()].iterrows():
                sim[f"{row['interface']}:{row['command']}:{row['trial']}"] = row.to_dict()
    for r in records:
        k = f"{r['interface']}:{r['command']}:{r['trial']}"
        if k in sim:
            r.setdefault("sim_row", sim[k])
    return RunData(path, records, summary, summary.get("provenance", {}), series)
