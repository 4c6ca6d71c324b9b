"""The dependency rule of docs/architecture.md: app → sim → planner → robots, terrains.

planner never imports app or sim; robots and terrains import neither planner, app nor sim;
sim never imports app. Checked on the source (every import statement, also local ones).
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FORBIDDEN = {
    "planner": {"app", "sim"},
    "robots": {"app", "sim", "planner"},
    "terrains": {"app", "sim", "planner"},
    "sim": {"app"},
    "numerics": {"app", "sim", "planner", "robots", "terrains"},
}


def imported_packages(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_dependencies_point_down(package):
    bad = []
    for path in sorted((ROOT / package).rglob("*.py")):
        hits = imported_packages(path) & FORBIDDEN[package]
        if hits:
            bad.append(f"{path.relative_to(ROOT)} imports {sorted(hits)}")
    assert not bad, "\n".join(bad)
