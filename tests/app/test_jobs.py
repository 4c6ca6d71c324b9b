"""The shared job runner: worker processes, queueing, cancel, time limits, TTL and bounds."""

from __future__ import annotations

import os
import time

import pytest

from app.jobs import JobRunner, RunnerBusy
from planner.errors import ScenarioError
from terrains import scenarios


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0); look at its state
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.fixture(scope="module")
def runner():
    r = JobRunner(max_workers=2, result_ttl_s=600.0)
    yield r
    r.shutdown()


def _wait_state(runner: JobRunner, job_id: str, state: str, timeout: float = 30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        info = runner.get(job_id)
        if info.state == state:
            return info
        time.sleep(0.01)
    raise AssertionError(f"job {job_id} never reached {state!r}: {runner.get(job_id)}")


def test_job_runs_in_another_process_and_reports_progress(runner):
    updates = []
    job = runner.submit("selftest", {"seconds": 0.4}, on_update=updates.append)
    info = runner.wait(job, timeout=60)
    assert info.state == "done", info
    assert info.result["echo"] == {"seconds": 0.4}
    assert info.result["pid"] != os.getpid()
    assert info.result["pid"] == info.pid
    assert info.progress == 1.0 and info.error is None
    assert info.created <= info.started <= info.finished
    states = [u.state for u in updates]
    assert states[0] == "running" and states[-1] == "done"
    fractions = [u.progress for u in updates if u.state == "running"]
    assert any(0 < f < 1 for f in fractions), fractions
    assert fractions == sorted(fractions)


def test_cancel_running_job_stops_its_process_within_a_second(runner):
    job = runner.submit("selftest", {"seconds": 30})
    info = _wait_state(runner, job, "running")
    time.sleep(0.3)  # let it really be working
    assert _alive(info.pid)
    t0 = time.monotonic()
    cancelled = runner.cancel(job)
    elapsed = time.monotonic() - t0
    assert cancelled.state == "cancelled"
    assert elapsed < 1.0
    assert not _alive(info.pid)
    assert runner.get(job).state == "cancelled"
    assert runner.get(job).result is None


def test_cancel_queued_job_never_starts():
    with JobRunner(max_workers=1) as r:
        first = r.submit("selftest", {"seconds": 10})
        second = r.submit("selftest", {"seconds": 0.1})
        _wait_state(r, first, "running")
        assert r.get(second).state == "queued"
        assert r.cancel(second).state == "cancelled"
        assert r.cancel(first).state == "cancelled"
        time.sleep(0.3)
        assert r.get(second).started is None


def test_at_most_max_workers_run_at_once():
    with JobRunner(max_workers=2) as r:
        ids = [r.submit("selftest", {"seconds": 0.6}) for _ in range(5)]
        peak = 0
        while not all(r.get(i).final for i in ids):
            peak = max(peak, sum(r.get(i).state == "running" for i in ids))
            time.sleep(0.01)
        assert peak == 2
        infos = [r.get(i) for i in ids]
        assert all(i.state == "done" for i in infos)
        # FIFO: each job starts no earlier than the one queued before it
        starts = [i.started for i in infos]
        assert starts == sorted(starts)


def test_time_limit_terminates_and_fails(runner):
    job = runner.submit("selftest", {"seconds": 30}, time_limit_s=0.5)
    info = runner.wait(job, timeout=10)
    assert info.state == "failed"
    assert info.error.startswith("time limit")
    assert info.finished - info.started < 2.0
    time.sleep(0.2)
    assert not _alive(info.pid)


def test_failures_are_reported_not_lost(runner):
    failing = runner.submit("selftest", {"fail": "the widget is broken"})
    crashing = runner.submit("selftest", {"exit": 7})
    f = runner.wait(failing, timeout=30)
    c = runner.wait(crashing, timeout=30)
    assert f.state == "failed" and "the widget is broken" in f.error
    assert c.state == "failed" and "code 7" in c.error
    aborted = runner.wait(runner.submit("selftest", {"abort": True}), timeout=30)
    assert aborted.state == "failed" and "SIGABRT" in aborted.error


def test_invalid_scenario_is_refused_at_submit_naming_the_field(runner):
    doc = scenarios.load("flat-littledog")
    doc["regions"][0]["mu"] = -1.0
    with pytest.raises(ScenarioError) as e:
        runner.submit("plan", doc)
    assert e.value.field == "regions[0].mu"
    with pytest.raises(ScenarioError) as e:
        runner.submit("plan", {**scenarios.load("flat-littledog"), "colour": "red"})
    assert e.value.field == "colour"
    with pytest.raises(ScenarioError):
        runner.submit("check", {"format": "legstudio.plan/1"})
    with pytest.raises(ScenarioError):
        runner.submit("plan", ["not", "a", "dict"])  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        runner.submit("dance", {})  # type: ignore[arg-type]


def test_unknown_job_is_a_key_error(runner):
    with pytest.raises(KeyError):
        runner.get("nope")
    with pytest.raises(KeyError):
        runner.cancel("nope")


def test_results_expire_after_ttl():
    with JobRunner(max_workers=1, result_ttl_s=0.3) as r:
        job = r.submit("selftest", {"seconds": 0.0})
        assert r.wait(job, timeout=30).state == "done"
        assert r.get(job).state == "done"
        time.sleep(0.5)
        with pytest.raises(KeyError):
            r.get(job)
        assert r.list() == []


def test_job_count_is_bounded():
    with JobRunner(max_workers=1, max_jobs=2) as r:
        done = r.submit("selftest", {"seconds": 0.0})
        assert r.wait(done, timeout=30).state == "done"
        a = r.submit("selftest", {"seconds": 10})
        b = r.submit("selftest", {"seconds": 10})  # evicts the finished one
        with pytest.raises(KeyError):
            r.get(done)
        with pytest.raises(RunnerBusy):
            r.submit("selftest", {"seconds": 0.0})
        assert {i.id for i in r.list()} == {a, b}


def test_shutdown_stops_running_workers():
    r = JobRunner(max_workers=1)
    job = r.submit("selftest", {"seconds": 30})
    info = _wait_state(r, job, "running")
    r.shutdown()
    assert r.get(job).state == "cancelled"
    assert not _alive(info.pid)
    with pytest.raises(RuntimeError):
        r.submit("selftest", {})


def test_plan_job_gives_the_plan_document(runner):
    doc = scenarios.load("flat-littledog")
    info = runner.wait(runner.submit("plan", doc), timeout=300)
    assert info.state == "done", info.error
    assert info.name == "flat-littledog"
    plan = info.result
    assert plan["format"] == "legstudio.plan/1"
    assert plan["scenario"]["name"] == "flat-littledog"
    assert plan["status"] == "optimal", plan["message"]
    assert plan["legs"] == ["LF", "RF", "LH", "RH"]
    # every foot ends on its nominal place around the goal (0.6, 0), yaw 0 (LittleDog's feet
    # at x ± 0.0993, y ± 0.0598): the goal cost (5000) puts them there to the millimetre
    final = {f["leg"]: f["position"] for f in plan["footsteps"]}
    nominal = {"LF": (0.0993, 0.0598), "RF": (0.0993, -0.0598), "LH": (-0.0993, 0.0598),
               "RH": (-0.0993, -0.0598)}  # fmt: skip
    for leg, (dx, dy) in nominal.items():
        assert final[leg][:2] == pytest.approx([0.6 + dx, dy], abs=2e-3), leg


def test_cancel_a_real_solve_within_a_second(runner):
    doc = scenarios.load("stepping_stones-hexapod")
    doc["solver"] = {"time_limit_s": 120.0}
    job = runner.submit("plan", doc)
    info = _wait_state(runner, job, "running")
    time.sleep(2.0)  # well into building / solving
    assert runner.get(job).state == "running", runner.get(job)
    t0 = time.monotonic()
    assert runner.cancel(job).state == "cancelled"
    assert time.monotonic() - t0 < 1.0
    assert not _alive(info.pid)


def test_default_job_limit_follows_the_stage_budget():
    """A plan job's limit: twice the scenario's stage-1 limit plus the margin; a null limit
    (automatic, sized by the planner) is bounded by the automatic budget's ceiling."""
    from app.jobs import TIME_LIMIT_MARGIN_S, default_time_limit
    from planner.scenario import AUTO_BUDGET_MAX_S

    assert default_time_limit("plan", {"solver": {"time_limit_s": 60}}) == 120 + TIME_LIMIT_MARGIN_S
    auto = 2 * AUTO_BUDGET_MAX_S + TIME_LIMIT_MARGIN_S
    assert default_time_limit("plan", {"solver": {}}) == auto
    assert default_time_limit("plan", {"solver": {"time_limit_s": None}}) == auto
    assert default_time_limit("plan", {"solver": "nonsense"}) == auto
    assert default_time_limit("check", {}) == 300.0
