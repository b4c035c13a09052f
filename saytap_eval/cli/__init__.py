"""The command line: argument parsing, argument checks and exit codes, nothing more.

``main`` (the parser and the small sub-commands), ``run`` (``saytap-eval run`` and
``recordings``), ``sim`` (``simulate``, ``train``, ``bench-controller``), ``report``
(``saytap-eval report``), ``options`` (argument checks and the resumed run's options).

Rule: may import every part; no part imports this package.
"""

from saytap_eval.cli.main import main

__all__ = ["main"]
