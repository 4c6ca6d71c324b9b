"""legstudio sweep (issue 13): the document, the terrain families, the local and Ray engines,
resuming, crashes and time-outs, the tables and the report.

The sweeps are tiny (flat ground, a goal 10-20 cm ahead, 8 footsteps, stage 1 solved in ~1-3 s):
a case plans and checks both motions in ~4 s.
"""

from __future__ import annotations

import base64
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main
from app.io import SCHEMA_DIR
from app.sweep.engine import COLUMN_NAMES, RUN_COLUMNS, run_sweep
from app.sweep.families import FAMILIES, scenario_for
from app.sweep.spec import expand, parse_sweep, schema
from planner.errors import ScenarioError

ROOT = Path(__file__).resolve().parents[2]

TINY = {
    "format": "legstudio.sweep/1",
    "name": "tiny",
    "seed": 1,
    "robots": ["littledog"],
    "families": [
        {"family": "flat", "count": 3, "params": {"goal_x": [0.1, 0.2]}, "push": [0.0, 0.02]}
    ],
    "motions": ["cwc", "zmp"],
    "check": {"trials": 1, "push_velocity": 0.02},
    "max_footsteps": 8,
    # stage 1 solves these in ~1-3 s; a limit that binds (a loaded machine) would make the
    # plans depend on the speed of the run, and the engines' rows differ. The case limit too:
    # at 120 s, Ray's first case (cold workers importing everything, both cores busy with the
    # other test worker) timed out in CI where the local engine's finished. Stage 1's 30 s bound
    # too, once (2026-12-18, a full run beside a study: five processes on two cores): Ray's
    # flat-0000 stopped at the limit "feasible" where the local engine's was "optimal"
    "limits": {"plan_time_s": 120, "case_time_s": 600},
}
CRASH = "f0-flat-0002-littledog"  # its worker aborts (SIGABRT)
ONCE = "f0-flat-0001-littledog"  # on Ray, its first worker aborts


def _tiny(**changes) -> dict:
    return json.loads(json.dumps(TINY)) | changes


def _same(rows: list[dict]) -> list[dict]:
    """The rows without the columns of the run (times, engine, worker)."""
    return [{k: v for k, v in r.items() if k not in RUN_COLUMNS} for r in rows]


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The tiny sweep on the local engine, 2 workers, the middle case's worker aborted."""
    out = tmp_path_factory.mktemp("sweep") / "out"
    summary = run_sweep(
        parse_sweep(TINY), out, workers=2, diagnostics={CRASH: "abort"}, progress=False
    )
    return out, summary


def test_local_sweep_rows_and_files(local_run):
    out, s = local_run
    assert (s.cases, s.ran, s.skipped) == (3, 3, 0)
    assert len(s.rows) == 6  # (case, robot, motion)
    assert [r["motion"] for r in s.rows] == ["cwc", "zmp"] * 3
    for r in s.rows:
        if r["case_id"] == CRASH:
            continue
        assert r["outcome"] in ("ok", "failed") and r["plan_status"] in ("optimal", "feasible")
        assert r["footstep_solve_s"] > 0 and r["sim_time_s"] > 0 and r["steps"] > 0
        assert r["min_cwc_margin"] is not None and r["engine"] == "local"
        assert r["trials"] == 1 and r["trials_passed"] in (0, 1) and r["trials_fell"] in (0, 1)
        # every verdict's distance from its threshold, and the pushed starts' verdict
        for col in ("goal_fraction", "goal_yaw_fraction", "foothold_fraction", "slip_fraction"):
            assert r[col] is not None and r[col] >= 0.0, col
        assert (r["foothold_fraction"] < 1.0 and r["slip_fraction"] < 1.0) or not r["check_ok"]
        assert r["passed_all"] == (r["check_ok"] and r["trials_passed"] == 1)
        # the pushed start's margin: below 1 where it passed (and did not fall)
        w = r["trials_worst_fraction"]
        assert w is not None and w >= 0.0 and (w <= 1.0 or r["trials_passed"] == 0)
        assert r["horizon"] == 8 and 0.0 <= r["plan_goal_yaw_error"] < 0.25
        assert 0.0 <= r["push"] <= 0.02
        assert 0.1 <= r["p_goal_x"] <= 0.2 and r["difficulty"] == r["p_goal_x"]
        d = out / "cases" / r["case_id"]
        for name in ("scenario.json", "plan.json", f"check-{r['motion']}.json", "result.json"):
            assert (d / name).is_file(), name
    assert not list(out.rglob("*.tmp"))  # atomic writes leave no temp files
    with open(out / "results.csv") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == COLUMN_NAMES and len(table) == 6
    import pyarrow.parquet as pq

    pt = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["case_id"] for r in pt] == [r["case_id"] for r in s.rows]
    assert pt[0]["check_ok"] == s.rows[0]["check_ok"] and pt[0]["gap"] == s.rows[0]["gap"]


def test_a_crashed_worker_is_recorded_and_the_others_finish(local_run):
    _out, s = local_run
    crashed = [r for r in s.rows if r["case_id"] == CRASH]
    assert [r["outcome"] for r in crashed] == ["crashed", "crashed"]
    assert "SIGABRT" in crashed[0]["reason"]
    assert all(r["plan_status"] for r in s.rows if r["case_id"] != CRASH)


def test_report_opens_offline(local_run):
    out, _s = local_run
    text = (out / "report.html").read_text()
    assert not re.search(r"https?://", text), "the report links off the page"
    assert not re.search(r"<(script|link)\b", text)
    images = re.findall(r'src="data:([^;"]+);base64,([^"]+)"', text)
    assert len(images) >= 4
    for mime, data in images:  # the embedded figures are PNGs that name no address either
        raw = base64.b64decode(data)
        assert mime == "image/png" and raw.startswith(b"\x89PNG")
        assert b"http" not in raw
    assert CRASH in text and "legstudio studio" in text  # the failed case, how to open it


def test_a_case_past_its_time_limit_is_recorded(tmp_path):
    doc = _tiny(limits={"plan_time_s": 30, "case_time_s": 1.5})
    doc["families"][0]["count"] = 1
    s = run_sweep(
        parse_sweep(doc), tmp_path / "out", diagnostics={"f0-flat-0000-littledog": "sleep"},
        report=False, progress=False,
    )  # fmt: skip
    assert [r["outcome"] for r in s.rows] == ["timeout", "timeout"]
    assert "1.5 s" in s.rows[0]["reason"]


def test_resume_after_ctrl_c_runs_only_the_missing_cases(tmp_path):
    """The command line on one worker, interrupted once the first case is written: it stops
    cleanly (exit 130, the tables of what finished); a rerun finishes only the missing cases.
    Three cases on one worker, so the interrupt lands while a later case runs (seconds each)."""
    doc = _tiny()
    doc["families"][0]["count"] = 3
    spec = tmp_path / "sweep.json"
    spec.write_text(json.dumps(doc))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "app.cli", "sweep", str(spec), "-o", str(out), "--workers", "1"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        # as from a terminal: a suite started in the background (`make test &`) runs with SIGINT
        # ignored, which every child inherits, and the CLI then ran on through the SIGINT
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    ids = [f"f0-flat-{i:04d}-littledog" for i in range(3)]
    first = out / "cases" / ids[0] / "result.json"
    end = time.monotonic() + 300
    while not first.exists() and time.monotonic() < end and proc.poll() is None:
        time.sleep(0.1)
    assert first.exists(), proc.communicate()
    proc.send_signal(signal.SIGINT)
    _o, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    assert re.search(r"1/3 cases .*, ETA \d+m\d\ds", err), err  # the progress line on stderr
    done = [i for i in ids if (out / "cases" / i / "result.json").exists()]
    assert ids[0] in done and len(done) < 3, done
    with open(out / "results.csv") as f:
        assert sorted({r["case_id"] for r in csv.DictReader(f)}) == done
    mtime = first.stat().st_mtime_ns
    s = run_sweep(parse_sweep(doc), out, report=False, progress=False)
    assert (s.ran, s.skipped, len(s.rows)) == (3 - len(done), len(done), 6)
    assert first.stat().st_mtime_ns == mtime  # the finished case was not run again


def test_cli_sweep_of_a_finished_folder(local_run, tmp_path, capsys):
    out, s = local_run
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    spec = tmp_path / "sweep.json"
    spec.write_text(json.dumps(TINY))
    assert main(["sweep", str(spec), "-o", str(copy), "--workers", "2"]) == 0
    assert "3 cases (0 run now, 3 already done)" in capsys.readouterr().out
    other = tmp_path / "other.json"
    other.write_text(json.dumps(_tiny(seed=2)))
    assert main(["sweep", str(other), "-o", str(copy)]) == 2  # another sweep's folder
    assert "outdir" in capsys.readouterr().err
    assert main(["sweep", str(spec), "-o", str(copy), "--address", "auto"]) == 2
    assert "--address" in capsys.readouterr().err  # a cluster address without --engine ray


def test_plans_from_a_finished_sweep_are_checked_not_planned(local_run, tmp_path):
    """--plans-from: every case with a plan there is checked on it (the same rows, the plan's
    own stage-1 times, the plan file copied); the crashed case had none and is planned; a
    sweep whose scenarios differ plans anew."""
    out, local = local_run
    s = run_sweep(parse_sweep(TINY), tmp_path / "re", workers=1, plans_from=out,
                  progress=False, report=False)  # fmt: skip
    for old, new in zip(local.rows, s.rows):
        if old["case_id"] == CRASH:
            assert new["plan_source"] == "planned" and new["outcome"] in ("ok", "failed")
            continue
        assert new["plan_source"] == "reused"
        assert new["footstep_solve_s"] == old["footstep_solve_s"]  # not planned again
        name = Path("cases", old["case_id"], "plan.json")
        assert (tmp_path / "re" / name).read_text() == (out / name).read_text()
    keep = [i for i, r in enumerate(local.rows) if r["case_id"] != CRASH]
    assert _same([s.rows[i] for i in keep]) == _same([local.rows[i] for i in keep])
    other = run_sweep(parse_sweep(_tiny(max_footsteps=12)), tmp_path / "other", plans_from=out,
                      progress=False, report=False, limit=1)  # fmt: skip
    assert {r["plan_source"] for r in other.rows} == {"planned"}
    assert main(["sweep", str(ROOT / "docs/studies/issue14/plates.json"), "-o",
                 str(tmp_path / "x"), "--plans-from", str(tmp_path)]) == 2  # fmt: skip


@pytest.mark.parametrize(
    "change, field",
    [
        ({"robots": ["dog"]}, "robots"),
        ({"motions": ["cwc", "walk"]}, "motions[1]"),
        ({"families": [{"family": "gaps", "params": {"width": 0.1}}]}, "families[0].params"),
        ({"families": [{"family": "gaps", "params": {"gap": [0.3, 0.1]}}]}, "families[0].params"),
        ({"families": [{"family": "stairs", "params": {"rise": 0.5}}]}, "families[0].params"),
        ({"families": [{"family": "lava"}]}, "families[0].family"),
        ({"families": [{"family": "flat", "count": 0}]}, "families[0].count"),
        ({"families": [{"family": "flat", "push": 2.0}]}, "families[0].push"),
        ({"scenarios": [{"scenario": "nowhere.json"}]}, "scenarios[0].scenario"),
        ({"limits": {"case_time_s": -1}}, "limits.case_time_s"),
        ({"check": {"trials": 1, "settings": {"slip": 1}}}, "check.settings.slip"),
        ({"seed": 1.5}, "seed"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_documents_are_refused_naming_the_field(change, field, tmp_path, capsys):
    doc = _tiny() | change
    with pytest.raises(ScenarioError) as e:
        expand(parse_sweep(doc), tmp_path)
    assert e.value.field == field, e.value
    spec = tmp_path / "bad.json"
    spec.write_text(json.dumps(doc))
    assert main(["sweep", str(spec), "-o", str(tmp_path / "o")]) == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_cases_are_reproducible_and_scenarios_repeat_with_perturbations():
    doc = _tiny(robots=["littledog", "go2"])
    doc["scenarios"] = [{"scenario": "flat-hexapod", "count": 2, "mu_scale": [0.5, 0.9],
                         "push": [0.01, 0.05]}]  # fmt: skip
    a, b = expand(parse_sweep(doc)), expand(parse_sweep(doc))
    assert [c.scenario for c in a] == [c.scenario for c in b]
    assert [c.id for c in a][:2] == ["f0-flat-0000-littledog", "f0-flat-0000-go2"]
    assert a[0].params == a[1].params and a[1].scenario["goal"]["xy"][0] == pytest.approx(
        2 * a[0].scenario["goal"]["xy"][0])  # fmt: skip
    reps = [c for c in a if c.source == "flat-hexapod"]
    assert len(reps) == 2 and reps[0].robot == "hexapod"
    assert 0.5 <= reps[0].mu_scale <= 0.9 and 0.01 <= reps[0].push <= 0.05
    assert reps[0].scenario["friction"] == pytest.approx(reps[0].mu_scale)
    assert reps[0].mu_scale != reps[1].mu_scale
    changed = expand(parse_sweep(doc | {"seed": 2}))
    assert changed[0].params != a[0].params


def test_automatic_horizon_for_every_case():
    """``max_footsteps: "auto"`` leaves every case's horizon to the planner (null); a number
    sets it; null keeps the family's, automatic like its built-in scene's."""
    auto = expand(parse_sweep(_tiny(max_footsteps="auto")))
    assert all(c.scenario["max_footsteps"] is None for c in auto)
    assert all(c.scenario["max_footsteps"] == 8 for c in expand(parse_sweep(_tiny())))
    family = expand(parse_sweep(_tiny(max_footsteps=None)))
    assert all(c.scenario["max_footsteps"] is None for c in family)


def test_pushed_starts_are_the_default_and_the_new_families_turn():
    """A study checks 4 pushed starts per case unless told otherwise; the zigzag's goal lies
    off the x axis, the turn's at the start rotated; all three plan with the automatic
    horizon."""
    doc = _tiny(families=[{"family": f} for f in ("plates", "zigzag", "turn")])
    del doc["check"], doc["max_footsteps"]
    cases = expand(parse_sweep(doc))
    assert all(c.check["trials"] == 4 for c in cases)
    plates, zigzag, turn = (c.scenario for c in cases)
    assert plates["max_footsteps"] is None and plates["goal"]["yaw"] == 0.0
    assert zigzag["max_footsteps"] is None and zigzag["goal"]["xy"][1] != 0.0
    assert turn["max_footsteps"] is None and turn["goal"]["xy"] == [0.0, 0.0]
    assert abs(turn["goal"]["yaw"]) == pytest.approx(1.57)


def test_the_published_schema_is_the_models():
    assert json.loads((SCHEMA_DIR / "sweep.schema.json").read_text()) == schema()


def _family_params(name: str):
    fam = FAMILIES[name]
    return st.fixed_dictionaries(
        {
            k: (
                st.integers(int(p.lo), int(p.hi)).map(float)
                if p.integer
                else st.floats(p.lo, p.hi, allow_nan=False)
            )  # fmt: skip
            for k, p in fam.params.items()
        }
    )


_case = st.sampled_from(sorted(FAMILIES)).flatmap(
    lambda f: st.tuples(
        st.just(f),
        _family_params(f),
        st.sampled_from(["littledog", "hexapod", "go2"]),
        st.integers(0, 2**31 - 1),
    )  # fmt: skip
)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_case)
def test_generated_terrains_are_valid_scenarios(case):
    """Every family, any parameters in range, any robot: a scenario the planner accepts, with
    the start and goal stances on the terrain (the planner's own pre-flight check)."""
    from app.io import parse_scenario
    from app.jobs import preflight_plan

    family, params, robot, seed = case
    doc = scenario_for(family, params, robot, seed, name="h")
    preflight_plan(parse_scenario(doc))
    again = scenario_for(family, params, robot, seed, name="h")
    assert again == doc  # seeded


#: per family, the parameters at the end of their range that make the most regions
MOST_REGIONS = {
    "stepping_stones": {"stone_size": "lo", "gap": "lo", "length": "hi", "density": "hi"},
    "plates": {"plate": "lo", "gap": "lo", "length": "hi"},
    "zigzag": {"legs": "hi", "leg": "hi", "stone_size": "lo", "gap": "lo", "angle": "hi",
               "width": "hi"},
    "turn": {"stones": "hi", "stone_size": "lo", "gap": "lo", "radius": "hi", "angle": "hi"},
    "gaps": {"pad": "lo", "gap": "lo"},
    "stairs": {"steps": "hi", "run": "lo", "rise": "hi"},
}  # fmt: skip


@pytest.mark.parametrize("family", sorted(MOST_REGIONS))
def test_the_most_regions_a_family_makes_are_a_valid_scenario(family):
    """The corner of the parameter box hypothesis rarely draws: the smallest stones and gaps
    over the longest field stay within the scenario's 200 regions (the stones family's 0.08 m
    stones made 272; the turn's 1 m ground of 0.1 m stones 356)."""
    from app.io import parse_scenario
    from app.jobs import preflight_plan

    params = FAMILIES[family].params
    p = {k: getattr(params[k], end) for k, end in MOST_REGIONS[family].items()}
    for robot in ("littledog", "go2", "hexapod"):
        preflight_plan(parse_scenario(scenario_for(family, p, robot, 3, name="h")))


@pytest.mark.slow
def test_ray_gives_the_local_rows(local_run, tmp_path):
    """The same sweep on a local Ray instance (2 CPUs): the same rows for the same seed; a case
    whose worker dies once is retried by Ray and finishes with the local rows; a case whose
    worker dies every time is recorded as crashed after Ray's retries."""
    import ray

    out, local = local_run
    marker = tmp_path / "died-once"
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    s = run_sweep(
        parse_sweep(TINY), tmp_path / "ray", engine="ray", workers=2, report=False,
        progress=False, diagnostics={ONCE: f"abort_once:{marker}", CRASH: "abort"},
    )  # fmt: skip
    assert not ray.is_initialized()  # the instance it started is shut down
    assert marker.exists()  # the first attempt died
    assert {r["engine"] for r in s.rows} == {"ray"}
    keep = [i for i, r in enumerate(local.rows) if r["case_id"] != CRASH]
    assert [s.rows[i]["case_id"] for i in keep][-1] == ONCE  # the retried case compared too
    ray_rows, local_rows = _same([s.rows[i] for i in keep]), _same([local.rows[i] for i in keep])
    diff = [(a["case_id"], a["motion"], k, a[k], b.get(k)) for a, b in zip(ray_rows, local_rows)
            for k in a if a[k] != b.get(k)]  # fmt: skip
    assert not diff, diff  # (case, motion, column, Ray's, local's): what differs, if anything
    assert ray_rows == local_rows
    crashed = [r for r in s.rows if r["case_id"] == CRASH]
    assert [r["outcome"] for r in crashed] == ["crashed", "crashed"]
    assert crashed[0]["attempts"] == 3 and "3 attempts" in crashed[0]["reason"]


@pytest.mark.slow
def test_ray_records_a_case_past_its_time_limit(tmp_path):
    """On Ray a case past ``case_time_s`` is cancelled and recorded; the sweep ends."""
    pytest.importorskip("ray")
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    doc = _tiny(limits={"plan_time_s": 30, "case_time_s": 2.0})
    doc["families"][0]["count"] = 1
    s = run_sweep(
        parse_sweep(doc), tmp_path / "ray", engine="ray", workers=1, report=False,
        progress=False, diagnostics={"f0-flat-0000-littledog": "sleep"},
    )  # fmt: skip
    assert [r["outcome"] for r in s.rows] == ["timeout", "timeout"]
    assert {r["engine"] for r in s.rows} == {"ray"} and "2 s" in s.rows[0]["reason"]


def test_summary_counts_the_motions_success_over_plans_that_reach_the_goal():
    """A physics verdict on a plan that stops short of the goal says nothing of the motion:
    the report's summary gives the success rate over the plans that reach it too."""
    from app.sweep.report import plan_reaches_goal, summary_cells

    def row(motion, outcome, err, fell=False, status="optimal"):
        return {"source": "rough", "robot": "littledog", "motion": motion, "outcome": outcome,
                "plan_goal_error_m": err, "plan_status": status, "fell": fell,
                "difficulty": 0.5}  # fmt: skip

    rows = [
        row("cwc", "ok", 0.01),
        row("cwc", "failed", 0.5),
        row("zmp", "failed", 0.01, True),
        row("zmp", "failed", 0.5),
        row("zmp", "no_plan", None, status="infeasible"),
    ]
    assert [plan_reaches_goal(r) for r in rows] == [True, False, True, False, False]
    # a turn whose plan stops 0.35 rad short of the goal's yaw does not reach it
    assert not plan_reaches_goal(row("cwc", "failed", 0.0) | {"plan_goal_yaw_error": 0.35})
    assert plan_reaches_goal(row("cwc", "ok", 0.0) | {"plan_goal_yaw_error": 0.05})
    cells = {c["motion"]: c for c in summary_cells(rows)}
    assert cells["cwc"] == {"source": "rough", "robot": "littledog", "motion": "cwc", "rows": 2,
                            "ok": 1, "at_goal": 1, "ok_at_goal": 1, "fell_at_goal": 0}  # fmt: skip
    assert cells["zmp"]["rows"] == 3 and cells["zmp"]["at_goal"] == 1
    assert cells["zmp"]["ok_at_goal"] == 0 and cells["zmp"]["fell_at_goal"] == 1


def test_verdict_cells_count_the_pushed_starts_and_the_margins():
    from app.sweep.report import render, verdict_cells

    def row(outcome, passed_all, foothold, trials_passed=4, status="optimal"):
        return {"source": "plates", "robot": "go2", "motion": "cwc", "outcome": outcome,
                "plan_status": status, "plan_goal_error_m": 0.0, "passed_all": passed_all,
                "trials": 4, "trials_passed": trials_passed, "foothold_fraction": foothold,
                "slip_fraction": 0.5, "goal_fraction": 0.1, "min_cwc_margin": 1.0,
                "difficulty": 0.2, "difficulty_name": "tilt", "case_id": "c"}  # fmt: skip

    rows = [row("ok", True, 0.2), row("ok", False, 0.6, 3), row("failed", False, 1.4, 0),
            row("no_plan", False, None, 0, "infeasible")]  # fmt: skip
    (c,) = verdict_cells(rows)
    assert (c["rows"], c["valid"], c["at_goal"], c["passed"], c["passed_all"]) == (4, 3, 3, 2, 1)
    assert (c["trials"], c["trials_passed"]) == (16, 7)
    assert c["foothold_fraction"][1] == pytest.approx(0.6)  # the median of the checked rows
    assert c["slip_fraction"] == pytest.approx((0.5, 0.5, 0.5))
    text = render(parse_sweep(TINY), rows, Path("."))
    assert "check passed (all pushed starts)" in text and "1 (25 %)" in text


@pytest.mark.parametrize("name", ["plates", "zigzag", "turn"])
def test_the_issue14_study_documents_expand(name):
    """docs/studies/issue14: at least 50 cases per (family, robot) for the three robots, both
    motions, 4 pushed starts, the automatic horizon (the study itself is too long for a test)."""
    from collections import Counter

    path = ROOT / "docs" / "studies" / "issue14" / f"{name}.json"
    spec = parse_sweep(path.read_text())
    cases = expand(spec, path.parent)
    cells = Counter((c.source, c.robot) for c in cases)
    assert set(cells) == {(name, r) for r in ("littledog", "go2", "hexapod")}
    assert min(cells.values()) >= 50
    assert spec.motions == ["cwc", "zmp"] and spec.check.trials == 4
    assert all(c.scenario["max_footsteps"] is None for c in cases)
