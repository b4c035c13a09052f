"""saytap-eval: evaluate language-to-gait interfaces the way SayTap (Tang et al., CoRL 2023) does.

The Python API (imported lazily, so ``import saytap_eval`` stays light and never loads mujoco or
torch)::

    from saytap_eval import RunConfig, OutputOptions, run_experiment, load_run
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"  # the only place: pyproject.toml reads it ([tool.setuptools.dynamic])

# name -> module that defines it; resolved on first access (PEP 562).
_LAZY = {
    "run_experiment": "saytap_eval.experiment.runner",
    "load_run": "saytap_eval.experiment.runner",
    "OutputOptions": "saytap_eval.experiment.runner",
    "ExperimentResult": "saytap_eval.experiment.runner",
    "RunConfig": "saytap_eval.runs.config",
    "OpenAIOptions": "saytap_eval.harness.providers",
    "LocalOptions": "saytap_eval.harness.providers",
    "ReplayOptions": "saytap_eval.harness.providers",
    "UsageError": "saytap_eval.errors",
    "ToolError": "saytap_eval.errors",
}

__all__ = ["ExperimentResult", "LocalOptions", "OpenAIOptions", "OutputOptions", "ReplayOptions", "RunConfig",
           "ToolError", "UsageError", "__version__", "load_run", "run_experiment"]

if TYPE_CHECKING:  # for type checkers and editors; at run time these load on first use
    from saytap_eval.errors import ToolError, UsageError
    from saytap_eval.experiment.runner import ExperimentResult, OutputOptions, load_run, run_experiment
    from saytap_eval.harness.providers import LocalOptions, OpenAIOptions, ReplayOptions
    from saytap_eval.runs.config import RunConfig


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'saytap_eval' has no attribute {name!r}")
