"""Plan and check jobs: submit, progress, cancel, and showing their results."""

from __future__ import annotations

import copy
import logging
import threading
import time
from pathlib import Path

from app.studio.base import StudioBase
from app.studio.status import _advice, plan_status
from app.studio_timeline import Timeline
from planner.errors import LegstudioError
from planner.scenario import MAX_FOOTSTEPS

log = logging.getLogger(__name__)


def surface_label(surface: str) -> str:
    """What a check ran on, in words: a check document's ``surface`` (``regions``, ``heightmap
    FILE``, ``mesh FILE``, ``regions: WHY``) with FILE's folders left out."""
    kind, _, rest = surface.partition(" ")
    if kind in ("heightmap", "mesh") and rest:
        return f"the source {kind} {Path(rest).name}"
    if surface.startswith("regions: "):
        return f"the regions' prisms ({surface.removeprefix('regions: ')})"
    return "the regions' prisms"


class JobsMixin(StudioBase):
    """Plan and check jobs: submit, progress, cancel, and showing their results."""

    def _wire_jobs(self) -> None:
        self.gui_plan.on_click(self._on_plan)
        self.gui_cancel.on_click(self._on_cancel)
        self.gui_check.on_click(lambda ev: self.request_check(ev.client))

    # ===================================================================== planning
    def _on_plan(self, ev) -> None:
        self.request_plan(ev.client)

    def request_plan(self, client=None) -> str | None:
        """Submit the current scenario as a plan job; refuse while a job runs. Returns its id."""
        with self._lock:
            return self._submit("plan", copy.deepcopy(self.scenario), client)

    def request_check(self, client=None) -> str | None:
        """Submit the shown plan to the MuJoCo check (sim.check); refuse while a job runs."""
        with self._lock:
            if self.plan is None:
                self._notify(
                    client, "No plan", "Press Plan first; the check runs a plan.", "yellow"
                )
                return None
            return self._submit("check", self._check_payload(copy.deepcopy(self.plan)), client)

    def _check_payload(self, plan: dict):
        """The check job of ``plan``: a plan whose scenario refers to a source surface
        (``terrain``) is checked on it, as ``legstudio check --surface auto`` does, when the
        file is the uploaded one (its SHA-256) or lies in the working folder; else on the
        regions' prisms (the check's ``surface`` says which, and why)."""
        from app.jobs import CheckRequest

        ref = (plan.get("scenario") or {}).get("terrain")
        if ref is None:
            return plan
        src, folders = self.surface, [str(Path.cwd())]
        if src is not None and ref.get("sha256") == src.sha256:
            folders.insert(0, str(src.folder()))
        return CheckRequest(plan, tuple(folders))

    def _submit(self, kind: str, payload: dict, client) -> str | None:
        """One studio job at a time (plan or check): a second request is refused, clearly."""
        if self.job_id is not None:
            info = self.runner.get(self.job_id)
            if not info.final:
                what = "plan" if self.job_kind == "plan" else "MuJoCo check"
                self._notify(
                    client,
                    f"A {what} is already running",
                    f"job {info.id} is {info.state} ({info.progress * 100:.0f} %). "
                    "Wait for it or press Cancel.",
                    "yellow",
                    6,
                )
                return None
        revision = self.revision
        try:
            job = self.runner.submit(
                kind,
                payload,
                on_update=lambda info: self._on_job_update(info, kind, revision),
            )
        except LegstudioError as e:
            self._notify(client, f"{kind.capitalize()} refused", str(e))
            return None
        self.job_id, self.job_kind = job, kind
        self.job_started = time.monotonic()
        self.gui_cancel.disabled = False
        self.gui_progress.value = 0.0
        self.gui_progress.animated = True
        verb = "Planning" if kind == "plan" else "Checking in MuJoCo"
        doc = payload.plan if hasattr(payload, "plan") else payload  # a CheckRequest's plan
        self.gui_status.content = (
            f"{verb} **{doc.get('name', self.scenario['name'])}** … (job {job})"
        )
        early, self._early_update = self._early_update, None
        if early is not None and early.id == job and not early.final:
            self._show_progress(early, kind)
        return job

    def _on_job_update(self, info, kind: str, revision: int) -> None:
        """Runs on the job runner's thread: keep it quick; hand final results to a thread."""
        if info.final:  # _finish_job checks (under the lock) that it is still our job
            threading.Thread(
                target=self._finish_job, args=(info, kind, revision), daemon=True
            ).start()
            return
        if self.job_id is None:  # submit() has not returned the id yet: keep it for _submit
            self._early_update = info
            return
        if info.id != self.job_id:
            return
        if kind == "plan" and info.interim is not None and self._interim_shown != info.id:
            # the anytime strategy's first complete plan: draw it now, the final replaces it
            self._interim_shown = info.id
            threading.Thread(target=self._show_interim, args=(info, revision), daemon=True).start()
        self._show_progress(info, kind)

    def _show_interim(self, info, revision: int) -> None:
        with self._lock:
            if info.id != self.job_id or info.interim is None:
                return
            self.show_plan(info.interim, revision, interim=True)

    def _show_progress(self, info, kind: str) -> None:
        self.gui_progress.value = 100.0 * float(info.progress)
        verb = "Planning" if kind == "plan" else "MuJoCo check"
        first = ""
        if kind == "plan" and self.plan_interim and self.plan is not None:
            t = self.plan["stats"].get("first_solution_s") or 0.0
            first = f"first plan drawn ({t:.2f} s), improving it. "
        self.gui_status.content = f"{verb} … {info.progress * 100:.0f} %: {first}{info.message}"

    def _finish_job(self, info, kind: str, revision: int) -> None:
        with self._lock:
            if info.id != self.job_id:
                return
            try:
                self._handle_result(info, kind, revision)
            finally:
                self.jobs_handled += 1  # last: the panel and scene show the outcome

    def _handle_result(self, info, kind: str, revision: int) -> None:
        with self._lock:
            self.job_id = None
            self.gui_cancel.disabled = True
            self.gui_progress.animated = False
            what = "Planning" if kind == "plan" else "MuJoCo check"
            if info.state == "cancelled":
                self.gui_status.content = f"{what} cancelled."
                self._notify(None, f"{what} cancelled", info.error or "cancelled", "yellow", 4)
                if kind == "check":
                    self._update_status()
                return
            if info.state == "failed" or info.result is None:
                self.gui_status.content = f"{what} failed: {info.error}"
                self._notify(None, f"{what} failed", f"{info.error}", "red", None)
                return
            self.gui_progress.value = 100.0  # done: a full bar (emptied when the plan goes)
            if kind == "plan":
                self.show_plan(info.result, revision)
            else:
                self.show_check(info.result)

    def show_check(self, check: dict) -> None:
        """Show a MuJoCo check: the verdict, and the simulated robot (orange) beside the plan."""
        with self._lock:
            if self.timeline is None:
                return
            self.check = check
            rec = check.get("recording") or {}
            self.drawn.show_sim(self._robot_model(), rec, self.layers["MuJoCo check"])
            verdict = "passed" if check.get("ok") else "failed"
            why = check.get("reason") or ""
            body = (
                f"on {surface_label(check.get('surface') or 'regions')}: "
                f"goal reached: {check.get('reached_goal')}, fell: {check.get('fell')}, "
                f"foothold error {1000 * check.get('max_foothold_error_m', 0):.0f} mm, "
                f"slip {1000 * check.get('max_slip_m', 0):.0f} mm" + (f" — {why}" if why else "")
            )
            self._notify(
                None, f"MuJoCo check {verdict}", body, "green" if check.get("ok") else "red", None
            )
            self._update_status()
            self.set_time(self.t)

    def show_plan(self, plan: dict, revision: int | None = None, interim: bool = False) -> None:
        """Display a plan document (dict) and move the playback to its start; ``interim``:
        the anytime strategy's first plan of a job still running (the final replaces it)."""
        with self._lock:
            self.plan_interim = interim
            status = plan["status"]
            if status in ("infeasible", "error") or not plan.get("footsteps"):
                self.gui_status.content = f"**{status}**: {plan.get('message', '')}"
                self._notify(None, f"Plan {status}", _advice(plan), "red", None)
                return
            self.plan = plan
            self.plan_revision = self.revision if revision is None else revision
            used = (plan.get("stats") or {}).get("max_footsteps")
            if self.scenario.get("max_footsteps") is None and isinstance(used, int):
                # the automatic horizon, greyed out; the slider ends at the scenario's bound,
                # the automatic horizon may go beyond it (up to 1000 steps): its label says so
                self.gui_horizon.value = min(MAX_FOOTSTEPS, used)
                self.gui_horizon.label = (
                    "Max footsteps" if used <= MAX_FOOTSTEPS else f"Max footsteps ({used})"
                )
            self.drawn.clear_sim()  # a check belongs to the plan it ran
            self.check = None
            self.timeline = Timeline(plan, self._robot_model())
            self.drawn.poses = None
            self._set_playing(False)
            self._sync_time_slider()
            self._draw_plan()
            self._start_reference_poses(self.timeline)
            self.set_time(0.0)
            self._update_status()
            self.scene_version += 1  # last: the scene and panel now show this plan
            if not self.timeline.planned_motion and not interim:
                self._notify(
                    None,
                    "Footsteps only",
                    "No motion stage in this plan: timing from the phases, "
                    "trunk above the feet (not planned).",
                    "yellow",
                    6,
                )

    def _update_status(self) -> None:
        p = self.plan
        if p is None:
            self.gui_status.content = "No plan yet: press **Plan**."
            if self.job_id is None:  # an empty bar under "No plan yet"
                self.gui_progress.value = 0.0
                self.gui_progress.animated = False
            return
        self.gui_status.content = plan_status(
            p,
            self.timeline.duration if self.timeline else 0.0,
            stale=self.plan_revision != self.revision,
            interim=self.plan_interim,
        )
        c = self.check
        if c is not None:
            verdict = "**passed**" if c.get("ok") else "**failed**"
            self.gui_status.content += (
                f"  \nMuJoCo check {verdict} (orange robot): goal {c.get('reached_goal')}, "
                f"fell {c.get('fell')}, foothold error "
                f"{1000 * c.get('max_foothold_error_m', 0):.0f} mm"
                + (f"  \n*{c['reason']}*" if c.get("reason") else "")
            )

    def _on_cancel(self, ev) -> None:
        with self._lock:
            if self.job_id is None:
                return
            self.runner.cancel(self.job_id)
