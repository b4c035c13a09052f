"""Benchmarks of a controller: the suites (``suites``), the benchmark run (``run``), the goals
(``goals``) and the controller card (``card``).

Rule: imports the sim core, ``sim.controllers`` and ``sim.train``'s configuration.
"""
