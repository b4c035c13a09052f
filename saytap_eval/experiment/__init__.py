"""The experiment: one run from its configuration to its folder and report.

``runner`` samples (harness), scores, writes the folder (runs), executes the templates in the
closed loop (``closed_loop``, ``batch``: the controller and the dynamics are resolved once, here)
and writes the report (report).

Rule: may import harness, sim, report, runs and language; nothing below imports this package.
"""

from saytap_eval.experiment.runner import (
    ExperimentResult,
    OutputOptions,
    load_run,
    run_answer_formats,
    run_experiment,
)

__all__ = ["ExperimentResult", "OutputOptions", "load_run", "run_answer_formats", "run_experiment"]
