"""Read a run folder back: records, summary, provenance and closed-loop time series."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from saytap_eval.runs.folder import latest, read_clips, read_series, read_summary, read_trials
from saytap_eval.runs.summary import sim_columns


@dataclass
class RunData:
    path: Path
    records: list[dict]
    summary: dict
    config: dict
    series: dict = field(default_factory=dict)
    clips: dict = field(default_factory=dict)  # clips/clips.json of the run (issue 24), {} when none

    @property
    def label(self) -> str:
        prov = self.config.get("provider", {})
        model = prov.get("model") or self.config.get("identity", {}).get("model", "?")
        structured = ", structured" if self.config.get("identity", {}).get("structured") else ""
        return f"{model} ({'replayed' if prov.get('provider') == 'replay' else 'live'}{structured})"


def load_run(path: Path) -> RunData:
    """A finished run folder, read through :mod:`saytap_eval.runs.folder` (RunFolderError when broken)."""
    path = Path(path)
    summary = read_summary(path)
    records = sorted((r.to_dict() for r in latest(read_trials(path)).values()),
                     key=lambda r: (r["interface"], r["command"], r["trial"]))
    series = read_series(path)
    for r in records:  # the closed-loop result is nested in each record; the report reads it flat
        if r.get("sim"):
            r.setdefault("sim_row", dict(sim_columns(r["sim"]), sim_status=r["sim"].get("status")))
    return RunData(path, records, summary, summary.get("provenance", {}), series, read_clips(path))
