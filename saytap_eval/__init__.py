"""saytap-eval: evaluate language-to-gait interfaces the way SayTap (Tang et al., CoRL 2023) does."""

__version__ = "0.1.0"
