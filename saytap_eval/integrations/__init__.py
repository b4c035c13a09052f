"""The toolkit inside other tools' ecosystems (optional extras).

``inspect_tasks``: the SayTap benchmark as inspect_ai tasks, one per interface
(``inspect eval saytap_eval/ours --model openai/gpt-4o --epochs 5 -T commands=basic``), registered
through inspect's ``inspect_ai`` entry-point group; the scorer is the command's domain checker, and
an optional closed-loop scorer walks the template with a controller. ``inspect_log``: an inspect log
of such a task -> an ordinary run folder (``saytap-eval import-inspect LOG --out DIR``), written by
the experiment itself, so the report, the paired comparison and the realized accuracy work on it.
Details: ``docs/inspect.md``.

Rule: may import experiment and everything below it; the command line (cli) imports this package
lazily, nothing below imports it. inspect_ai (the ``inspect`` extra) is imported by
``inspect_tasks`` at its top (inspect loads it only where inspect_ai is installed) and inside
functions elsewhere.
"""
