"""Domain-knowledge checkers, one per kind of command (paper App. E).

The paper implemented "a domain knowledge based check program for each command" and published
none; these are ours. A checker takes a Template and its command's params and returns a Verdict
with a reason a person can read. The rule each one applies is written in its docstring.
Other installed packages add checkers through the ``saytap_eval.checkers`` entry-point group
(saytap_eval/registry.py).

This folder is the package ``saytap_eval.language.checkers`` (pyproject.toml maps it). Rule: it
imports the language core's constants and template and the registry only (tests/language checks it,
as import-linter cannot see this folder); submodules import ``base``, never this
package.
"""

from saytap_eval.language.checkers.base import (
    CORRECT,
    INCORRECT,
    NOANSWER,
    Checker,
    Verdict,
    bad,
    checker,
    get_checker,
    names,
    noanswer,
    ok,
    run_checker,
)

# Importing a built-in registers it, so this order is the registry's order.
# isort: off
from saytap_eval.language.checkers import gaits, stance, special, extended  # noqa: E402,F401
# isort: on

__all__ = ["CORRECT", "INCORRECT", "NOANSWER", "Checker", "Verdict", "bad", "checker", "get_checker", "names",
           "noanswer", "ok", "run_checker"]
