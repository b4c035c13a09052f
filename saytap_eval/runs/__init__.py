"""Run folders: the typed records of a run and the only code that reads or writes its files.

``folder`` reads and writes every file of a run folder (``responses.jsonl``, ``config.json``,
``summary.json``, ``scores.csv``, ``per_command.csv``, ``sim_series.npz``) and holds its lock;
``config`` is the run's configuration (``RunConfig``) as the folder keeps it; ``summary`` turns
records into the summary and the tables; ``outputs`` writes a finished run's summary files and
compares it with a baseline (``read_baseline`` checks one whole); ``prices`` reads ``report
--prices`` tables; ``jsonio`` is every reader's JSON (strict UTF-8, expected type, bounded nesting
and size, errors naming file and line), which the harness's recording readers share.

Rule: imports ``saytap_eval.language``, ``saytap_eval.errors`` and ``saytap_eval.paths`` only.
"""
