"""The language core: what a command and an answer are, and how an answer is judged.

Modules: ``constants`` (foot orders, velocities, rates), ``template`` (the 4 x T contact pattern),
``parsing`` and ``structured`` (model text and JSON answers -> fields), ``generator`` (the paper's
random pattern generator, App. A), ``commands`` (the 30 commands), ``paper`` (the paper's own
numbers and words), ``prompts`` (Jinja rendering), ``interfaces`` (the registry of interfaces),
``checkers`` (``checkers/`` at the top of the repository: one rule per kind of command), ``judge``
(answer -> verdict; trial keys, seeds and the judge's version) and ``realized`` (what the robot
did, judged by the same checkers).

Rule: imports ``saytap_eval.registry``, ``saytap_eval.paths`` and ``saytap_eval.errors`` only,
besides numpy and jinja2. This package's ``__init__`` imports nothing, so importing one module
never loads the rest.
"""
