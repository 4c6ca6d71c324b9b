"""Scenario documents: built-ins validate, bad input names the field, files save atomically."""

import json
import os
import stat

import pytest

from app.io import load_scenario, parse_scenario, save_document, schemas
from planner.errors import ScenarioError
from terrains import scenarios

BASE = {
    "format": "legstudio.scenario/1",
    "robot": "littledog",
    "regions": [{"vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]}],
    "start": {"xy": [0.5, 0.5], "yaw": 0.0},
    "goal": {"xy": [0.6, 0.5], "yaw": 0.0},
}


@pytest.mark.parametrize("name", scenarios.names())
def test_builtin_scenarios_validate(name):
    sc = load_scenario(name)
    assert sc.name == name
    assert sc.robot in name


def test_builtin_files_match_generator():
    for name, doc in scenarios.build_all().items():
        assert scenarios.path_of(name).read_text() == scenarios.dumps(doc), name


def test_thesis_scenes_present():
    stones = scenarios.load("stepping_stones-littledog")
    assert len(stones["regions"]) == 13
    assert stones["goal"]["xy"] == [2.0, 0.0]
    assert stones["goal"]["yaw"] == pytest.approx(0.785398, abs=1e-5)
    assert len(scenarios.load("tilted_blocks-hexapod")["regions"]) == 4
    rough = load_scenario("rough-littledog")
    assert all(r.mu == 0.5 for r in rough.region_objects())


@pytest.mark.parametrize(
    "patch, field",
    [
        ({"robot": "spot"}, "robot"),
        ({"friction": 0.0}, "friction"),
        ({"friction": True}, "friction"),
        ({"max_footsteps": 1.5}, "max_footsteps"),
        ({"regions": [{"vertices": [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]]}]}, "regions[0]"),
        ({"regions": [{"vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0]], "mu": -1}]}, "regions[0].mu"),
        ({"start": {"xy": [0.0]}}, "start.xy"),
        ({"colour": "red"}, "colour"),
        ({"goal": {"xy": [float("nan"), 0.0]}}, "goal.xy[0]"),
    ],
)
def test_bad_input_names_the_field(patch, field):
    doc = {**BASE, **patch}
    with pytest.raises(ScenarioError) as e:
        parse_scenario(doc)
    assert e.value.field == field, str(e.value)


def test_a_region_hiding_another_is_refused_naming_both():
    """A 5 cm block drawn over the ground region hides the ground under it: refused before
    solving, the message names both regions; the same block level with the ground passes."""
    ground = {"vertices": [[-1, -1, 0], [2, -1, 0], [2, 1, 0], [-1, 1, 0]]}
    block = {"vertices": [[0.5, -0.2, 0.05], [0.8, -0.2, 0.05], [0.8, 0.2, 0.05],
                          [0.5, 0.2, 0.05]]}  # fmt: skip
    with pytest.raises(ScenarioError) as e:
        parse_scenario({**BASE, "regions": [ground, block]})
    assert e.value.field == "regions", str(e.value)
    assert "regions.1 overlaps regions.0" in str(e.value) and "5.0 cm" in str(e.value)
    level = {"vertices": [[x, y, 0.0] for x, y, _ in block["vertices"]]}
    parse_scenario({**BASE, "regions": [ground, level]})


def test_malformed_json():
    with pytest.raises(ScenarioError):
        parse_scenario("{not json")


def test_atomic_save_roundtrip(tmp_path):
    sc = parse_scenario(BASE)
    p = save_document(tmp_path / "s.json", sc)
    assert parse_scenario(p.read_text()) == sc
    assert [q.name for q in tmp_path.iterdir()] == ["s.json"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_atomic_save_gives_the_umask_mode_and_keeps_an_existing_files(tmp_path, umask, mode):
    """A new file gets 0666 less the umask (what open() gives), not the temp file's 0600; an
    overwritten file keeps its own mode."""
    old = os.umask(umask)
    try:
        p = save_document(tmp_path / "plan.json", {"format": "x", "n": 1})
        assert stat.S_IMODE(p.stat().st_mode) == mode
        os.chmod(p, 0o604)
        save_document(p, {"format": "x", "n": 2})
        assert stat.S_IMODE(p.stat().st_mode) == 0o604
        assert json.loads(p.read_text())["n"] == 2
    finally:
        os.umask(old)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["plan.json"]


def test_published_schemas_are_current():
    from app.io import SCHEMA_DIR

    for name, schema in schemas().items():
        assert json.loads((SCHEMA_DIR / name).read_text()) == schema, f"regenerate {name}"
