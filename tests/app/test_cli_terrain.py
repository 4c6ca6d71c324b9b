"""``legstudio terrain``: a heightmap or mesh → a valid scenario written atomically with exit
0; bad input (unreadable file, bad resolution, no steppable area, start or goal off the
regions) → one line naming the problem on stderr and a non-zero exit, never a traceback."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.cli import main
from app.io import load_scenario
from terrains import surfaces
from terrains.data import EXAMPLES, path

STAIRS = EXAMPLES["stairs_landing"]


def _args(file, out, *, start="0.2,0,0", goal="1.26,0,0", extra=()):
    return ["terrain", str(file), "-o", str(out), "--robot", "littledog", "--start", start,
            "--goal", goal, *extra]  # fmt: skip


def _grid(ex) -> list[str]:
    return ["--resolution", str(ex["resolution"]), "--origin", ",".join(map(str, ex["origin"]))]


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_heightmap_to_scenario(tmp_path, capsys):
    out = tmp_path / "sub" / "stairs.json"
    rc = main(_args(path("stairs_landing"), out, extra=_grid(STAIRS)))
    assert rc == 0
    assert "5 regions" in capsys.readouterr().out
    scenario = load_scenario(out)
    assert scenario.robot == "littledog" and len(scenario.regions) == 5
    assert scenario.terrain is not None
    assert (out.parent / scenario.terrain.file).resolve() == path("stairs_landing").resolve()
    assert scenario.terrain.resolution == 0.01 and scenario.terrain.origin == [0.005, -0.345]
    assert not list(out.parent.glob(".*.tmp"))  # written through a temporary file
    # the document without a terrain reference is unchanged: hand-made scenarios stay valid
    doc = json.loads(out.read_text())
    del doc["terrain"]
    assert load_scenario_text(tmp_path, doc).terrain is None


def load_scenario_text(tmp_path, doc):
    p = tmp_path / "plain.json"
    p.write_text(json.dumps(doc))
    return load_scenario(p)


def test_mesh_to_scenario(tmp_path, capsys):
    surf = surfaces.stairs(steps=3, rise=0.03, run=0.22, landing=0.4, width=0.7)
    mesh = tmp_path / "stairs.stl"
    surf.heightmap.to_mesh().export(mesh)
    out = tmp_path / "mesh.json"
    assert main(_args(mesh, out)) == 0
    scenario = load_scenario(out)
    assert scenario.terrain is not None and scenario.terrain.kind == "mesh"
    assert len(scenario.regions) == 5


def test_png_to_scenario(tmp_path):
    from PIL import Image

    surf = surfaces.stairs(steps=3, rise=0.03, run=0.22, landing=0.4, width=0.7)
    counts = np.round(surf.heightmap.heights / 0.001).astype(np.uint16)  # 1 mm per count
    png = tmp_path / "stairs.png"
    Image.fromarray(counts).save(png)
    out = tmp_path / "png.json"
    assert main(_args(png, out, extra=_grid(STAIRS))) == 0
    assert len(load_scenario(out).regions) == 5


@pytest.mark.parametrize(
    "setup, extra, expect",
    [
        ("missing", ["--resolution", "0.01"], "file: no file"),
        ("garbage", ["--resolution", "0.01"], "file: cannot read h.npy"),
        ("stairs", [], "resolution: stairs_landing.npy is a heightmap"),
        ("steep", ["--resolution", "0.01"], "surface: no steppable area"),
        ("stairs", ["--resolution", "0.01", "--origin", "5,5"], "start: the LF foot"),
    ],
)
def test_bad_input_is_one_line(tmp_path, capsys, setup, extra, expect):
    f = {"missing": tmp_path / "none.npy", "garbage": tmp_path / "h.npy",
         "stairs": path("stairs_landing"), "steep": tmp_path / "steep.npy"}[setup]  # fmt: skip
    if setup == "garbage":
        f.write_bytes(b"not an array")
    if setup == "steep":
        X, _ = np.meshgrid(np.arange(80) * 0.01, np.arange(60) * 0.01)
        np.save(f, 1.5 * X)
    out = tmp_path / "s.json"
    rc = main(_args(f, out, extra=extra))
    assert rc != 0
    line = _one_line_error(capsys)
    assert line.startswith("legstudio terrain: ") and expect in line, line
    assert not out.exists()


def test_goal_off_the_regions(tmp_path, capsys):
    rc = main(_args(path("stairs_landing"), tmp_path / "s.json", goal="3,0,0", extra=_grid(STAIRS)))
    assert rc != 0
    assert "goal: the LF foot" in _one_line_error(capsys)


@pytest.mark.parametrize("bad", [["--resolution", "0"], ["--resolution", "-1"],
                                 ["--resolution", "nan"]])  # fmt: skip
def test_non_positive_resolution(tmp_path, capsys, bad):
    with pytest.raises(SystemExit) as e:
        main(_args(path("stairs_landing"), tmp_path / "s.json", extra=bad))
    assert e.value.code != 0
    err = capsys.readouterr().err
    assert "--resolution: must be a positive number" in err and "Traceback" not in err
