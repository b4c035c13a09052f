"""Interfaces between language and gait, registered by name.

An interface is one Jinja prompt in ``prompts/``, one parser (model text -> fields) and one
builder (fields -> Template), and optionally a JSON schema of its structured answer. The built-in
four register here in this order; other installed packages add theirs through the
``saytap_eval.interfaces`` entry-point group (saytap_eval/registry.py), after the built-ins.
``get_interface`` lists the registered names in its error. Submodules import ``base``, never this
package.
"""

from saytap_eval.language.interfaces.base import Interface, get_interface, names, register

# Importing a built-in registers it, so this order is the registry's order.
# isort: off
from saytap_eval.language.interfaces import ours, gait, sinusoid, phase  # noqa: E402
# isort: on

__all__ = ["Interface", "get_interface", "names", "register", "gait", "ours", "phase", "sinusoid"]
