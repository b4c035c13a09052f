"""Arguments the bench scripts share: ``NAME=POLICY_PT`` controller pairs, the teacher's options,
and the one-thread setting of the scripts that run the MPC."""

from __future__ import annotations

import re
from contextlib import contextmanager
from pathlib import Path

NAME = re.compile(r"[A-Za-z0-9_.+-]+")


def named_files(texts: list[str], error, option: str = "--policy", what: str = "POLICY_PT") -> dict[str, str]:
    """``OPTION NAME=FILE`` values as {name: path}, in order; ``error`` (``ArgumentParser.error``)
    reports a malformed pair, a missing file or a repeated name and exits."""
    pairs: dict[str, str] = {}
    for text in texts:
        name, eq, path = text.partition("=")
        if not eq or not NAME.fullmatch(name) or not Path(path).is_file():
            error(f"{option} {text}: expected NAME={what} (NAME of letters, digits, _ . + -) with an existing file")
        if name in pairs:
            error(f"{option} {name} given twice")
        pairs[name] = path
    return pairs


def named_policies(texts: list[str], error) -> dict[str, str]:
    """``--policy NAME=POLICY_PT`` values as {name: path} (:func:`named_files`)."""
    return named_files(texts, error)


def add_teacher_options(ap) -> None:
    """The distillation teacher's options, as ``saytap-eval distill`` names them (over its defaults)."""
    import argparse

    ap.add_argument("--teacher-friction", type=float, default=None, help="the teacher's friction (default: 0.75 x true)")
    ap.add_argument("--teacher-latency", default="0", metavar="robot|L",
                    help="the teacher solves where this much latency leaves the robot: 'robot' (its own) or L "
                         "substeps on every robot (sim/train/teacher.py; default 0: the current state)")
    ap.add_argument("--teacher-fit", action=argparse.BooleanOptionalAction, default=None,
                    help="as distill's --teacher-fit / --no-teacher-fit (default: distill's)")
    ap.add_argument("--teacher-set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a field of the teacher's MPCParams over distill's defaults, as distill's --teacher-set (repeatable)")


TEACHER_OPTIONS = ("teacher_friction", "teacher_latency", "teacher_fit", "teacher_set")
"""The destinations of :func:`add_teacher_options`."""


def teacher_options_given(ap, a) -> bool:
    """Whether any option of :func:`add_teacher_options` differs from its default on ``ap``."""
    return any(getattr(a, k) != ap.get_default(k) for k in TEACHER_OPTIONS)


def teacher_settings(a, error):
    """The ``TeacherSettings`` the options of :func:`add_teacher_options` give, read as distill reads
    them; ``error`` (``ArgumentParser.error``) reports a bad one and exits, before any simulation."""
    from dataclasses import replace

    from saytap_eval.cli.distill import parse_latency, parse_teacher_set
    from saytap_eval.errors import UsageError
    from saytap_eval.sim.train.distill import default_config

    try:
        d = default_config()
        teacher = replace(d.teacher, mu=a.teacher_friction, latency=parse_latency(a.teacher_latency),
                          fields=tuple(parse_teacher_set(a.teacher_set, d.teacher_set)),
                          fit=d.teacher.fit if a.teacher_fit is None else a.teacher_fit)
        teacher.params()
    except (UsageError, ValueError) as exc:
        error(str(exc))
    return teacher


@contextmanager
def one_thread():
    """torch and BLAS on one thread: the QP's matrices are small, more threads only fight (mpc/rollout.py)."""
    import torch
    from threadpoolctl import threadpool_limits

    torch.set_num_threads(1)
    with threadpool_limits(1, "blas"):
        yield
