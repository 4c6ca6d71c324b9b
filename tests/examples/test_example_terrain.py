"""examples/05_terrain_from_a_heightmap.py runs and writes a valid scenario."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from app.io import load_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "05_terrain_from_a_heightmap.py"


def test_05_segments_and_saves(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("example_05", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / "stairs.json"
    assert module.main(["stairs_landing", "-o", str(out)]) == 0
    scenario = load_scenario(out)
    assert len(scenario.regions) == 5 and scenario.terrain is not None
    printed = capsys.readouterr().out
    assert "region 4" in printed and "wrote" in printed
