"""HAND-WRITTEN answers for unit tests. None of these came from a language model.

Recorded model outputs live in ``results/recordings/`` with their provenance; these are
test fixtures written by the developers, in each interface's answer format.
"""

TROT = ["11111111111111111000000000", "00000000011111111111111111",
        "00000000011111111111111111", "11111111111111111000000000"]
PACE = ["11111111100001111111110000", "00001111111110000111111111",
        "11111111100001111111110000", "00001111111110000111111111"]
BOUND = ["11111111111100000000000000", "11111111111100000000000000",
         "00000011111111111100000000", "00000011111111111100000000"]
STAND = ["1" * 26] * 4
ZERO = "0" * 26
ONE = "1" * 26


def ours(velocity, rows, prose=True):
    """An answer in the SayTap format, optionally wrapped in prose and a code fence."""
    body = f"Output: {velocity}\n" + "\n".join(f"{f}: {r}" for f, r in zip(("FL", "FR", "RL", "RR"), rows))
    return f"Sure! Here is the pattern:\n```\n{body}\n```\nHope this helps." if prose else body


def lift(i):
    rows = [ONE] * 4
    rows[i] = ZERO
    return rows


# A correct SayTap answer for every command id (1-30).
_SPEEDS = [0.0, 0.5, 1.0, -0.5, -1.0]
_GAIT_ROWS = {"BOUND": BOUND, "TROT": TROT, "PACE": PACE}
CORRECT_OURS = {1: ours(0.0, STAND)}
CORRECT_OURS.update({2 + i: ours(0.0, lift(i)) for i in range(4)})
for s, v in enumerate(_SPEEDS):
    for g, gait in enumerate(("BOUND", "TROT", "PACE")):
        CORRECT_OURS[6 + 3 * s + g] = ours(v, _GAIT_ROWS[gait])
CORRECT_OURS[21] = ours(0.0, ["11111110000000", "00000000111111",
                             "00000000111111", "11111110000000"])
CORRECT_OURS[22] = ours(0.5, ["11111111111110000000000000", "11110000111100001111000000",
                             "00000000000001111111111111", "11111111111110000000000000"])
CORRECT_OURS[23] = ours(0.0, [ZERO, ONE, ONE, ZERO])
CORRECT_OURS[24] = ours(0.5, ["11111111000000001111111111", "11111111111100000000111111",
                             "00001111111111111111000000", ZERO])
# One whole bound cycle, then one whole pace cycle (52 steps; the command allows a longer pattern).
# The earlier answer (the first 13 steps of each) was wrong: its "bound" had no suspension phase.
CORRECT_OURS[25] = ours(0.5, [b + p for b, p in zip(BOUND, PACE)])
CORRECT_OURS[26] = ours(0.0, BOUND)
CORRECT_OURS[27] = ours(-0.5, TROT)
CORRECT_OURS[28] = ours(1.0, ["11110000000000", "00000001111000", "11110000000000", "00000001111000"])
CORRECT_OURS[29] = ours(0.5, ["11111111111111111000000000", "00000000011111111111111111",
                             "00000000000000000000000011", "11111111111111111000000000"])
CORRECT_OURS[30] = ours(1.0, BOUND)

# Malformed answers: each must give `noanswer` with a reason.
MALFORMED = {
    "no pattern": "I think the robot should trot. Output: 0.5",
    "three rows": "Output: 0.5\nFL: 1100\nFR: 0011\nRL: 0011",
    "five rows": "Output: 0.5\nFL: 1100\nFR: 0011\nRL: 0011\nRR: 1100\nS: 0000",
    "ragged rows": "Output: 0.5\nFL: 1100\nFR: 00110\nRL: 0011\nRR: 1100",
    "non-binary": "Output: 0.5\nFL: 1120\nFR: 0011\nRL: 0011\nRR: 1100",
    "missing velocity": "FL: 1100\nFR: 0011\nRL: 0011\nRR: 1100",
    "empty text": "",
    "whitespace only": "   \n\n ",
}

# Baseline 1 and Baseline 2 answers (hand-written) for a few commands, with the verdict expected.
GAIT_ANSWERS = [
    (1, "Output: 0.0\nGait: STAND_STILL", "correct"),
    (10, "Output: 0.5\nGait: TROT", "correct"),
    (12, "```\nOutput: 1.0\nGait: BOUND\n```", "correct"),
    (20, "Output: -1.0\nGait: PACE", "correct"),
    (13, "Output: 0.5\nGait: TROT", "incorrect"),
    (8, "Output: 0.0\nGait: TROT", "incorrect"),
    (7, "Output: 0.0\nGait: GALLOP", "noanswer"),
]
SINUSOID_ANSWERS = [
    (10, "Output: 0.5\nFL: 0.13 10 -0.36\nFR: 0.13 8.7 -0.36\nRL: 0.13 8.7 -0.36\nRR: 0.13 10 -0.36", "correct"),
    (6, "Output: 0.0\nFL: 0.2 10 -0.36\nFR: 0.2 10 -0.36\nRL: 0.2 8.6 -0.36\nRR: 0.2 8.6 -0.36", "correct"),
    (20, "Output: -1.0\nFL: 0.5 8.9 0.58\nFR: 0.5 7 0.58\nRL: 0.5 8.9 0.58\nRR: 0.5 7 0.58", "correct"),
    (1, "Output: 0.0\nFL: 1 0 2\nFR: 1 0 2\nRL: 1 0 2\nRR: 1 0 2", "correct"),
    (7, "Output: 0.0\nFL: 0.13 10 -0.36\nFR: 0.13 10 -0.36\nRL: 0.13 10 -0.36\nRR: 0.13 10 -0.36", "incorrect"),
    (7, "Output: 0.0\nFL: 0.13 10\nFR: 0.13 10 -0.36\nRL: 0.13 10 -0.36\nRR: 0.13 10 -0.36", "noanswer"),
]


def phase(velocity, params):
    """An answer in the gait-parameter format: per foot 'frequency offset duty'."""
    return f"Output: {velocity}\n" + "\n".join(f"{f}: {p}" for f, p in zip(("FL", "FR", "RL", "RR"), params))


PHASE_TROT = ["1.92 0 0.65", "1.92 0.34 0.65", "1.92 0.34 0.65", "1.92 0 0.65"]
PHASE_BOUND = ["1.92 0 0.46", "1.92 0 0.46", "1.92 0.23 0.46", "1.92 0.23 0.46"]
PHASE_PACE = ["3.85 0 0.69", "3.85 0.3 0.69", "3.85 0 0.69", "3.85 0.3 0.69"]
PHASE_ANSWERS = [
    (10, phase(0.5, PHASE_TROT), "correct"),
    (6, phase(0.0, PHASE_BOUND), "correct"),
    (20, phase(-1.0, PHASE_PACE), "correct"),
    (1, phase(0.0, ["2 0 1"] * 4), "correct"),
    (2, phase(0.0, ["0 0 0", "0 0 1", "0 0 1", "0 0 1"]), "correct"),
    (7, phase(0.0, ["2 0 0.5", "2 0.5 0.5", "2 0.5 0.5", "2 0 0.5"]), "correct"),  # the Playground trot table
    (8, phase(0.0, ["2 0 0.5", "2 0.5 0.5", "2 0 0.5", "2 0.5 0.5"]), "correct"),  # its pace
    (22, phase(0.5, ["1.92 0 0.65", "3.85 0.5 0.5", "1.92 0.34 0.65", "1.92 0 0.65"]), "correct"),
    (12, phase(1.0, ["3 0 0.4", "3 0 0.4", "3 0.4 0.4", "3 0.4 0.4"]), "incorrect"),  # bound, only 18% in flight
    (7, phase(0.0, ["2 0 0.5"] * 4), "incorrect"),           # every foot at once: a pronk
    (7, phase(0.0, ["2 0 0.5", "2 1.2 0.5", "2 0.5 0.5", "2 0 0.5"]), "noanswer"),  # offset outside [0, 1)
    (7, phase(0.0, ["30 0 0.5"] * 4), "noanswer"),            # above 25 Hz
    (7, phase(0.0, ["1.9 0 0.5", "2.3 0.5 0.5", "2.3 0.5 0.5", "1.9 0 0.5"]), "noanswer"),  # no common cycle <= 200
    (7, "Output: 0.0\nFL: 2 0\nFR: 2 0.5 0.5\nRL: 2 0.5 0.5\nRR: 2 0 0.5", "noanswer"),
]

# --- added for judge v3 (issue 21); the fixtures above are unchanged ---
# Command 21 with a suspension phase of two steps (40 ms, the shortest phase judge v3 counts) twice per
# cycle. CORRECT_OURS[21] above has a single 20 ms all-zero column (step 8); judge v3 calls that no
# suspension phase, as issue 21 asks (see docs/judge-v3-moves.md, "fixtures").
TROT_SUSPENSION_40MS = ours(0.0, ["1111110000000000", "0000000011111100",
                                  "0000000011111100", "1111110000000000"])
