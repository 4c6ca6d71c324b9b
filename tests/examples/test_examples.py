"""The numbered examples: each has a title docstring and a main(), and runs as it is."""

from __future__ import annotations

import ast
import importlib.util
import json
import re
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FILES = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f"example_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_examples_exist_and_are_numbered():
    assert len(FILES) >= 3
    numbers = [int(p.name[:2]) for p in FILES]
    assert numbers == list(range(1, len(FILES) + 1))


@pytest.mark.parametrize("path", FILES, ids=[p.name for p in FILES])
def test_example_shape(path):
    tree = ast.parse(path.read_text())
    doc = ast.get_docstring(tree)
    assert doc, "module docstring missing"
    title = doc.splitlines()[0]
    assert re.match(r"^[A-Z].*[a-z.]$", title) and len(title) <= 100, title
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    assert mains, "no main()"
    last = tree.body[-1]
    assert isinstance(last, ast.If) and "__main__" in ast.unparse(last.test)


def test_01_plans_and_saves(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert _load(EXAMPLES / "01_plan_a_scenario.py").main(["flat-littledog", "-o", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert plan["format"] == "legstudio.plan/1"
    assert plan["scenario"]["name"] == "flat-littledog"
    assert "wrote" in capsys.readouterr().out


def test_02_posts_to_a_server_and_saves(tmp_path, capsys):
    out = tmp_path / "plan.json"
    module = _load(EXAMPLES / "02_post_to_rest_api.py")
    assert module.main(["--scenario", "flat-littledog", "-o", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert plan["format"] == "legstudio.plan/1"
    assert plan["scenario"]["name"] == "flat-littledog"
    printed = capsys.readouterr().out
    assert "done" in printed and "wrote" in printed


def test_04_prints_the_first_plan_then_the_final_one(capsys):
    assert _load(EXAMPLES / "04_anytime_first_plan.py").main(["flat-littledog"]) == 0
    out = capsys.readouterr().out
    assert out.index("first plan after") < out.index("final plan after")
    assert out.count("incumbent at") == 2 and "gap none (not proven)" in out
