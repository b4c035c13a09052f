"""The paper's reported GPT-4 accuracies (Fig. 5), as recovered in the reference sheet, section 6.

These are the paper's numbers, drawn beside ours in reports and labelled as the paper's; they
are never used to score anything. Per-command bars are multiples of 0.2 (5 samples each).
"""

from __future__ import annotations

OVERALL = {"ours": 0.968, "gait": 0.68, "sinusoid": 0.552}

_ROWS = {
    "ours": [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1] + [1] * 5 + [0.2, 1, 1, 1, 1],
    "gait": [1, 0, .2, .4, .4, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1] + [1] * 5 + [0, 0, 0, 0, 0],
    "sinusoid": [0, 0, 0, 0, 0, 1, 1, .2, .8, 1, 0, 1, 1, .4, .8] + [1] * 5 + [.6, 0, 1, 0, 0],
}
PER_COMMAND: dict[str, dict[int, float]] = {k: {i + 1: float(v) for i, v in enumerate(row)} for k, row in _ROWS.items()}
assert all(len(v) == 25 for v in PER_COMMAND.values())
SOURCE = "Tang et al., SayTap (CoRL 2023), Fig. 5: GPT-4, temperature 0.5, 5 samples per command"

# The motion the paper observed on its robot for the extended commands (Table 2, verbatim; Sec. 4,
# "based on the subjective evaluation": judged by eye, so there is no number to draw).
# Keyed by this toolkit's command ids 26-30.
OBSERVED = {
    26: "Jumping up and down",
    27: "Moving backward slowly in trotting gaits",
    28: "Pacing fast, with its feet barely touching the ground",
    29: "Struggling to walk, with its RL leg hardly moving",
    30: "Bounding fast forward toward the prey",
}
OBSERVED_SOURCE = "Tang et al., SayTap (CoRL 2023), Table 2: observed robot motion (subjective evaluation)"
