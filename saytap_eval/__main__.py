"""``python -m saytap_eval`` is the ``saytap-eval`` command."""

import sys

from saytap_eval.cli import main

sys.exit(main())
