"""The built wheel: it carries its data inside ``saytap_eval``, nothing generic at top level, and the
installed package runs from an empty folder without writing into itself.

Building the wheel takes a few seconds (once per module); ``-m "not packaging"`` skips these.
"""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from saytap_eval.harness.recordings import DEFAULT_SET

ROOT = Path(__file__).parents[1]
pytestmark = pytest.mark.packaging


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    # Build from a copy of the files git would commit: a stale build/ in the checkout could leak
    # removed modules into the wheel, and the checkout must stay free of build litter.
    src = tmp_path_factory.mktemp("src")
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True,
                            capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        if (ROOT / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, src / rel)
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out),
                    str(src)], check=True, capture_output=True)
    (whl,) = out.glob("saytap_eval-*.whl")
    return whl


def test_wheel_carries_the_data_and_nothing_generic_at_top_level(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {n.split("/")[0] for n in names} == {"saytap_eval", f"{wheel.name.split('-py3')[0]}.dist-info"}
    data = "saytap_eval/_data/"
    expected = {
        "saytap_eval/language/checkers/__init__.py", "saytap_eval/language/checkers/gaits.py",
        "saytap_eval/report/report.html.j2", "saytap_eval/sim/assets/a1.xml",
        data + "policy/default.toml", data + "policy/v4/policy.pt", data + "policy/v4/CARD.md",
        data + "policy/v4/learning_curve.png", data + "policy/v4/benchmark.csv",
        data + f"recordings/{DEFAULT_SET}/answers.jsonl", data + f"recordings/{DEFAULT_SET}/manifest.json",
    }
    # every module (a new sub-package must be listed in pyproject.toml), prompt, command table and
    # shipped recording of the repository is in the wheel
    expected |= {p.relative_to(ROOT).as_posix() for p in (ROOT / "saytap_eval").rglob("*.py")}
    expected |= {"saytap_eval/language/checkers/" + p.name for p in (ROOT / "checkers").glob("*.py")}
    for folder, inside in (("prompts", "prompts"), ("commands", "commands"), ("results/recordings", "recordings")):
        expected |= {data + inside + "/" + p.relative_to(ROOT / folder).as_posix()
                     for p in (ROOT / folder).rglob("*") if p.is_file()}
    # every shipped controller (paper, v2, v3, v4: a folder with a policy.pt) and its card ship; no
    # training folder (checkpoints) does
    expected |= {data + "policy/" + p.relative_to(ROOT / "policy").as_posix()
                 for d in (ROOT / "policy").glob("*/policy.pt") for p in d.parent.glob("*") if p.is_file()}
    assert expected <= names, sorted(expected - names)
    assert not [n for n in names if n.startswith(data + "policy/") and "/training/" in n]
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    entry = zipfile.ZipFile(wheel).read(next(n for n in names if n.endswith("entry_points.txt"))).decode()
    assert "saytap-eval = saytap_eval.cli.main:main" in entry


def test_the_wheel_is_versioned_by_the_package(wheel):
    """pyproject.toml takes the version from ``saytap_eval.__version__`` (one place): the wheel's
    metadata, the name it is built under and every run record say the same."""
    from saytap_eval import __version__

    with zipfile.ZipFile(wheel) as z:
        meta = z.read(next(n for n in z.namelist() if n.endswith(".dist-info/METADATA")))
    assert f"Version: {__version__}\n" in meta.decode()
    assert wheel.name.startswith(f"saytap_eval-{__version__}-")


def test_installed_wheel_runs_from_an_empty_folder(wheel, tmp_path):
    target, cwd = tmp_path / "site", tmp_path / "work"
    cwd.mkdir()
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "-q", "--target", str(target),
                    str(wheel)], check=True, capture_output=True)
    before = sorted(p for p in target.rglob("*") if "__pycache__" not in p.parts)
    env = {"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    where = subprocess.run([sys.executable, "-c", "import saytap_eval.paths as p, saytap_eval.language.checkers as c; "
                            "print(p.prompts_dir()); print(p.shipped_recordings_dir()); print(c.__file__)"],
                           cwd=cwd, env=env, check=True, capture_output=True, text=True).stdout.split()
    assert all(Path(w).is_relative_to(target) for w in where), where
    run = subprocess.run([sys.executable, "-m", "saytap_eval", "run", "--interface", "ours", "--commands", "1-3",
                          "--no-sim", "--quiet"], cwd=cwd, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert len(list((cwd / "results").glob("run-*/summary.json"))) == 1
    assert len(list((cwd / "reports").glob("*/index.html"))) == 1
    assert sorted(p for p in target.rglob("*") if "__pycache__" not in p.parts) == before  # nothing written inside
