"""The judge's version (what ``--resume`` compares) is computed from every file a verdict depends on."""

import shutil

from saytap_eval.language import checkers, judge
from saytap_eval.paths import prompts_dir


def test_every_source_of_a_verdict_is_hashed():
    names = {(f.parent.name, f.name) for f in judge.judge_sources()}
    # the modules a hand-kept list once left out decide verdicts too
    assert {("language", "structured.py"), ("language", "generator.py"), ("language", "judge.py"),
            ("interfaces", "ours.py"), ("checkers", "gaits.py"), ("checkers", "_rows.py")} <= names
    assert {("prompts", p.name) for p in prompts_dir().glob("*.j2")} <= names
    assert all(f.is_file() for f in judge.judge_sources())


def test_an_edit_to_any_source_changes_the_version(tmp_path):
    copies = []
    for f in judge.judge_sources():
        dst = tmp_path / str(len(copies)) / f.parent.name / f.name
        dst.parent.mkdir(parents=True)
        shutil.copyfile(f, dst)
        copies.append(dst)
    base = judge.sources_digest(copies)
    assert base == judge.judge_version()  # the copies hash like the originals: names and bytes only
    for f in copies:
        original = f.read_bytes()
        f.write_bytes(original + b"\n# an edit\n")
        assert judge.sources_digest(copies) != base, f"editing {f.parent.name}/{f.name} left the version unchanged"
        f.write_bytes(original)
    assert judge.sources_digest(copies) == base


def test_checkers_import_only_the_language_core():
    """import-linter cannot see checkers/ (mapped into the package from outside it), so this test
    states its rule: checkers import the language core's constants and template, each other and the registry."""
    import ast
    from pathlib import Path

    allowed = ("saytap_eval.language.constants", "saytap_eval.language.template", "saytap_eval.language.checkers",
               "saytap_eval.registry")
    folder = Path(checkers.__file__).parent
    bad = []
    for f in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("saytap_eval"):
                if not node.module.startswith(allowed):
                    bad.append(f"{f.name}: {node.module}")
            elif isinstance(node, ast.Import) and any(a.name.startswith("saytap_eval") for a in node.names):
                bad.append(f"{f.name}: import {', '.join(a.name for a in node.names)}")
    assert not bad, bad
