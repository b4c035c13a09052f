"""Controllers: the boundary (``base``), the learned MLP policies (``policy``) and their names.

Rule: imports the sim core; ``base`` imports no controller.
"""
