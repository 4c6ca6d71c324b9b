"""``report.html`` of a sweep: one self-contained page (figures as base64 PNG, no script, no
link off the page), so it opens offline.

Tables: success rates per (family, robot, motion), and the verdicts with their margins (plans
valid, checks passed, passed on every pushed start, how far each verdict lies from its
threshold). Figures: success rate against difficulty per family and motion, the thresholds'
fractions, CDFs of the solve times, histograms of the planned minimum CWC margin, the failure
reasons; then a table of the failed cases with the commands that open them.
"""

from __future__ import annotations

import base64
import html
import io
import re
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from app.io import atomic_write_text
from app.sweep.spec import Sweep

OK = "ok"


def _png(fig) -> str:
    buf = io.BytesIO()
    # no Software tag: matplotlib's names its web site, and the page links nowhere
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight", metadata={"Software": None})
    import matplotlib.pyplot as plt

    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    return f'<img alt="figure" src="data:image/png;base64,{data}">'


def _series(rows: list[dict]) -> dict[tuple[str, str, str], list[dict]]:
    out: dict[tuple[str, str, str], list[dict]] = defaultdict(list)
    for r in rows:
        out[(r["source"], r["robot"], r["motion"])].append(r)
    return out


def _success_figure(rows: list[dict]):
    import matplotlib.pyplot as plt

    sources = sorted({r["source"] for r in rows})
    fig, axes = plt.subplots(1, len(sources), figsize=(4.2 * len(sources), 3.2), squeeze=False)
    for ax, src in zip(axes[0], sources):
        sub = [r for r in rows if r["source"] == src]
        name = sub[0]["difficulty_name"]
        for (_src, robot, motion), rs in sorted(_series(sub).items()):
            x = np.array([float(r["difficulty"] or 0.0) for r in rs])
            ok = np.array([r["outcome"] == OK for r in rs], dtype=float)
            edges = np.unique(np.quantile(x, np.linspace(0, 1, min(6, len(set(x)) + 1))))
            if len(edges) < 2:
                xs, ys = [x.mean()], [ok.mean()]
            else:
                idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
                xs = [x[idx == b].mean() for b in range(len(edges) - 1) if (idx == b).any()]
                ys = [ok[idx == b].mean() for b in range(len(edges) - 1) if (idx == b).any()]
            ax.plot(xs, ys, "o-" if motion == "cwc" else "s--", label=f"{robot} {motion}")
        ax.set_title(src)
        ax.set_xlabel(name)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("success rate")
        ax.legend(fontsize=7)
    return fig


def _cdf_figure(rows: list[dict]):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2))
    plans = {(r["case_id"]): r for r in rows if r.get("plan_status")}
    for ax, col, title in zip(
        axes,
        ("first_solution_s", "footstep_solve_s", "motion_solve_s"),
        ("stage 1, first plan", "stage 1", "stage 2"),
    ):
        by_robot: dict[str, list[float]] = defaultdict(list)
        for r in plans.values():
            if r.get(col) is not None:
                by_robot[r["robot"]].append(float(r[col]))
        for robot, v in sorted(by_robot.items()):
            v = np.sort(v)
            ax.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=robot)
        ax.set_title(f"{title}: solve time CDF")
        ax.set_xlabel("s")
        ax.set_ylim(0, 1.02)
        if by_robot:
            ax.legend(fontsize=7)
    return fig


def _margin_figure(rows: list[dict]):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.2))
    for (robot, motion), v in sorted(_group(rows, "min_cwc_margin").items()):
        ax.hist(v, bins=20, alpha=0.5, label=f"{robot} {motion}")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("planned minimum CWC margin")
    ax.set_ylabel("cases")
    ax.legend(fontsize=7)
    return fig


def _group(rows: list[dict], col: str) -> dict[tuple[str, str], list[float]]:
    out: dict[tuple[str, str], list[float]] = defaultdict(list)
    for r in rows:
        if r.get(col) is not None:
            out[(r["robot"], r["motion"])].append(float(r[col]))
    return out


def reason_class(row: dict) -> str:
    """A failure reason without its numbers, so equal failures count together."""
    if row["outcome"] == OK:
        return ""
    text = row.get("reason") or row.get("check_reason") or row["outcome"]
    text = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "#", text.split(";")[0])
    return f"{row['outcome']}: {text[:90]}"


def _reasons_figure(rows: list[dict]):
    import matplotlib.pyplot as plt

    counts = Counter(reason_class(r) for r in rows if r["outcome"] != OK).most_common(12)
    fig, ax = plt.subplots(figsize=(9, 0.4 * max(2, len(counts)) + 0.8))
    if counts:
        labels, n = zip(*counts)
        ax.barh(range(len(n)), n)
        ax.set_yticks(range(len(n)), [lab[:70] for lab in labels], fontsize=7)
        ax.invert_yaxis()
    ax.set_xlabel("rows")
    ax.set_title("failure reasons")
    return fig


def _table(rows: list[dict], outdir: Path) -> str:
    failed = [r for r in rows if r["outcome"] != OK]
    if not failed:
        return "<p>No failed cases.</p>"
    head = "<tr><th>case</th><th>robot</th><th>motion</th><th>outcome</th><th>reason</th>"
    head += "<th>open it</th></tr>"
    body = []
    for r in failed[:500]:
        d = f"cases/{r['case_id']}"
        cmds = [f"legstudio check {d}/plan.json --motion {r['motion']}"] if r.get(
            "plan_status") else []  # fmt: skip
        cmds.append(f"legstudio studio --scenario {d}/scenario.json")
        body.append(
            "<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
                r["case_id"], r["robot"], r["motion"], r["outcome"],
                (r.get("reason") or "")[:200])) + "<td><code>"
            + "</code><br><code>".join(html.escape(c) for c in cmds) + "</code></td></tr>"
        )  # fmt: skip
    more = f"<p>({len(failed) - 500} more in results.csv)</p>" if len(failed) > 500 else ""
    return f"<table>{head}{''.join(body)}</table>{more}"


def plan_reaches_goal(row: dict) -> bool:
    """The plan itself ends within the check's default goal tolerances of the goal
    (``GOAL_FRACTION`` x the robot's nominal trunk height, and the default yaw tolerance where
    the row has the plan's yaw error): a physics verdict on a plan that stops short says
    nothing of the motion."""
    import robots
    from sim.document import GOAL_FRACTION, CheckSettings

    err = row.get("plan_goal_error_m")
    if err is None or row.get("plan_status") not in ("optimal", "feasible"):
        return False
    yaw = row.get("plan_goal_yaw_error")
    if yaw is not None and float(yaw) > CheckSettings().goal_yaw_tolerance:
        return False
    return float(err) <= GOAL_FRACTION * robots.load(row["robot"]).nominal_height


def summary_cells(rows: list[dict]) -> list[dict]:
    """Per (source, robot, motion): rows, passed, the plans that reach the goal and how many
    of those pass and fall (the motion's own success rate), as dicts."""
    out = []
    for (src, robot, motion), rs in sorted(_series(rows).items()):
        at_goal = [r for r in rs if plan_reaches_goal(r)]
        out.append({
            "source": src, "robot": robot, "motion": motion, "rows": len(rs),
            "ok": sum(r["outcome"] == OK for r in rs), "at_goal": len(at_goal),
            "ok_at_goal": sum(r["outcome"] == OK for r in at_goal),
            "fell_at_goal": sum(bool(r.get("fell")) for r in at_goal),
        })  # fmt: skip
    return out


def _summary(rows: list[dict]) -> str:
    out = ["<table><tr><th>source</th><th>robot</th><th>motion</th><th>rows</th>"
           "<th>ok</th><th>success</th><th>plans at the goal</th><th>ok of those</th>"
           "<th>fell of those</th></tr>"]  # fmt: skip
    for c in summary_cells(rows):
        n, k = c["rows"], c["at_goal"]
        rate = f"{c['ok_at_goal']} ({100 * c['ok_at_goal'] / k:.0f} %)" if k else "–"
        out.append(
            f"<tr><td>{html.escape(c['source'])}</td><td>{c['robot']}</td><td>{c['motion']}</td>"
            f"<td>{n}</td><td>{c['ok']}</td><td>{100 * c['ok'] / n:.0f} %</td><td>{k}</td>"
            f"<td>{rate}</td><td>{c['fell_at_goal'] if k else '–'}</td></tr>"
        )
    return "".join(out) + "</table>"


#: the verdict columns of the margins table and figure: (column, what it measures)
MARGINS = [
    ("foothold_fraction", "foothold error / tolerance"),
    ("slip_fraction", "slip / tolerance"),
    ("goal_fraction", "goal error / tolerance"),
    # the pushed starts' threshold nearest its limit, per case (sim.check.Robustness.worst)
    ("trials_worst_fraction", "pushed starts: worst threshold fraction"),
]


#: the fractions figure's right edge (a fall's foothold error is metres: 100x its tolerance)
FRACTION_CLIP = 3.0


def _quantiles(v: list[float]) -> tuple[float, float, float] | None:
    """10th, 50th and 90th percentiles, or None for no values."""
    if not v:
        return None
    q = np.quantile(np.asarray(v, dtype=float), [0.1, 0.5, 0.9])
    return float(q[0]), float(q[1]), float(q[2])


def verdict_cells(rows: list[dict]) -> list[dict]:
    """Per (source, robot, motion): rows, valid plans (optimal or feasible), plans that reach
    the goal, checks passed, checks passed on every pushed start too (``passed_all``), the
    pushed starts passed of those run, and the 10/50/90 % quantiles of each
    :data:`MARGINS` fraction and of the planned minimum CWC margin over the checked rows."""
    out = []
    for (src, robot, motion), rs in sorted(_series(rows).items()):
        cell = {
            "source": src, "robot": robot, "motion": motion, "rows": len(rs),
            "valid": sum(r.get("plan_status") in ("optimal", "feasible") for r in rs),
            "at_goal": sum(plan_reaches_goal(r) for r in rs),
            "passed": sum(r["outcome"] == OK for r in rs),
            "passed_all": sum(r["outcome"] == OK and bool(r.get("passed_all")) for r in rs),
            "trials": sum(int(r.get("trials") or 0) for r in rs),
            "trials_passed": sum(int(r.get("trials_passed") or 0) for r in rs),
        }  # fmt: skip
        for col, _what in [*MARGINS, ("min_cwc_margin", "")]:
            cell[col] = _quantiles([float(r[col]) for r in rs if r.get(col) is not None])
        out.append(cell)
    return out


def _verdicts(rows: list[dict]) -> str:
    def q(v) -> str:
        return "–" if v is None else f"{v[1]:.2f} [{v[0]:.2f}, {v[2]:.2f}]"

    def pct(k: int, n: int) -> str:
        return f"{k} ({100 * k / n:.0f} %)" if n else "–"

    out = ["<table><tr><th>source</th><th>robot</th><th>motion</th><th>rows</th>"
           "<th>plans valid</th><th>plans at the goal</th><th>check passed</th>"
           "<th>check passed (all pushed starts)</th><th>pushed starts passed</th>"
           + "".join(f"<th>{html.escape(w)}</th>" for _c, w in MARGINS)
           + "<th>planned min CWC margin</th></tr>"]  # fmt: skip
    for c in verdict_cells(rows):
        n = c["rows"]
        out.append(
            f"<tr><td>{html.escape(c['source'])}</td><td>{c['robot']}</td><td>{c['motion']}</td>"
            f"<td>{n}</td><td>{pct(c['valid'], n)}</td><td>{pct(c['at_goal'], n)}</td>"
            f"<td>{pct(c['passed'], n)}</td><td>{pct(c['passed_all'], n)}</td>"
            f"<td>{pct(c['trials_passed'], c['trials'])}</td>"
            + "".join(f"<td>{q(c[col])}</td>" for col, _w in MARGINS)
            + f"<td>{q(c['min_cwc_margin'])}</td></tr>"
        )
    return "".join(out) + "</table>"


def _fractions_figure(rows: list[dict]):
    """Box plots of each threshold's fraction per (source, robot, motion), clipped at
    :data:`FRACTION_CLIP`; 1 is the threshold (beyond it: failed on it)."""
    import matplotlib.pyplot as plt

    cells = sorted(_series(rows).items())
    labels = [f"{src} {robot} {motion}" for (src, robot, motion), _rs in cells]
    fig, axes = plt.subplots(1, len(MARGINS), figsize=(3.6 * len(MARGINS) + 1.5,
                             0.9 + 0.28 * max(2, len(cells))), squeeze=False,
                             sharey=True)  # fmt: skip
    for ax, (col, what) in zip(axes[0], MARGINS):
        data = [[min(float(r[col]), FRACTION_CLIP) for r in rs if r.get(col) is not None]
                for _k, rs in cells]  # fmt: skip
        pos = [i + 1 for i, d in enumerate(data) if d]
        if pos:
            ax.boxplot([data[i - 1] for i in pos], positions=pos, orientation="horizontal",
                       whis=(5, 95))  # fmt: skip
        ax.set_yticks(range(1, len(cells) + 1), labels, fontsize=7)
        ax.axvline(1.0, color="r", lw=0.8)
        ax.set_xlim(0.0, FRACTION_CLIP * 1.02)
        ax.set_xlabel(f"{what} (clipped at {FRACTION_CLIP:g})")
    return fig


STYLE = (
    "body{font-family:sans-serif;margin:2em;max-width:1400px}"
    "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px}"
    "img{max-width:100%}code{font-size:11px}"
)


def render(spec: Sweep, rows: list[dict], outdir: Path) -> str:
    """The report page as text."""
    import matplotlib

    matplotlib.use("Agg")
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>sweep {html.escape(spec.name)}"
        f"</title><style>{STYLE}</style></head><body>",
        f"<h1>Sweep {html.escape(spec.name)}</h1>",
        f"<p>{html.escape(spec.description)}</p>" if spec.description else "",
        f"<p>{len(rows)} rows (case, robot, motion); seed {spec.seed}; "
        f"engine {', '.join(sorted({str(r.get('engine')) for r in rows})) or '-'}. "
        "Success = the MuJoCo check's verdict ok.</p>",
    ]
    if rows:
        parts += [
            "<h2>Success rates</h2>", _summary(rows),
            "<h2>Verdicts and margins</h2>",
            "<p>Per cell: plans valid (status optimal or feasible), the unpushed check "
            "passed, passed on every pushed start too, the pushed starts passed of those run; "
            "then each verdict's measured / tolerance, median [10 %, 90 %] over the checked "
            "rows (below 1 passes).</p>", _verdicts(rows),
            _png(_fractions_figure(rows)),
            "<h2>Success rate against difficulty</h2>", _png(_success_figure(rows)),
            "<h2>Solve times</h2>", _png(_cdf_figure(rows)),
            "<h2>Planned CWC margins</h2>", _png(_margin_figure(rows)),
            "<h2>Failure reasons</h2>", _png(_reasons_figure(rows)),
        ]  # fmt: skip
    parts += [
        "<h2>Failed cases</h2>",
        "<p>Paths are relative to the sweep's folder. The studio opens built-in scenarios by "
        "name only (<code>--scenario BUILTIN</code>); a case's scenario file is loaded with its "
        "<em>Upload scenario</em> button.</p>",
        _table(rows, outdir),
        "</body></html>\n",
    ]
    return "".join(parts)


def write_report(outdir: Path, spec: Sweep, rows: list[dict]) -> Path:
    return atomic_write_text(Path(outdir) / "report.html", render(spec, rows, Path(outdir)))
