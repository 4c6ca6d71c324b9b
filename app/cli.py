"""The ``legstudio`` command line (contract in docs/contract.md).

Exit status 0 when a plan/check document was written (whatever its status); non-zero with a
one-line reason on stderr when the input was invalid.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import typing
from pathlib import Path

from planner.errors import LegstudioError, ScenarioError


def _cmd_plan(args: argparse.Namespace) -> int:
    from app.io import load_scenario, save_document
    from planner.pipeline import plan

    scenario = load_scenario(args.scenario)

    def progress(frac: float, msg: str) -> None:
        if not args.quiet:
            print(f"[{frac * 100:5.1f}%] {msg}", file=sys.stderr)

    def first(p) -> None:  # the anytime strategy's first complete plan (stage 1)
        if not args.quiet:
            st = p.stats
            err = "" if st.goal_error_m is None else f", {st.goal_error_m:.3f} m from the goal"
            n = sum(1 for f in p.footsteps if f.phase > 0)
            msg = (f"[first plan] {st.first_solution_s or 0.0:.2f} s: {n} steps, objective "
                   f"{st.objective or 0.0:.6g}{err} (the MIQPs improve it now)")  # fmt: skip
            print(msg, file=sys.stderr)

    result = plan(scenario, progress=progress, motion=not args.no_motion, on_first=first)
    out = Path(args.output) if args.output else Path(f"{scenario.name}.plan.json")
    _rebase_terrain(result, Path(args.scenario), out)
    save_document(out, result)
    if args.fingerprint:
        from app.io import atomic_write_text
        from planner.fingerprint import dumps, fingerprint

        atomic_write_text(args.fingerprint, dumps(fingerprint(result)))
    n_steps = sum(1 for f in result.footsteps if f.phase > 0)
    goal = result.stats.goal_error_m
    route = result.stats.route or {}
    detour = (
        f", around a {route['length_m']:.2f} m route ({len(route.get('path', [])) - 2} way points)"
        if route and not route.get("straight", True)
        else ""
    )
    print(
        f"{out}: {result.status}, {n_steps} steps"
        + ("" if goal is None else f", {goal:.3f} m from the goal")
        + detour
        + f", footsteps {result.stats.footstep_solve_s:.2f} s, "
        f"motion {result.stats.motion_solve_s:.2f} s"
        + (f" — {result.message}" if result.message else "")
    )
    return 0


def _rebase_terrain(result, scenario_path: Path, out: Path) -> None:
    """A document's ``terrain.file`` is relative to the document's own folder: the plan
    written to ``out`` gets its scenario's surface path relative to ``out``'s folder."""
    ref = result.scenario.terrain
    if ref is None or Path(ref.file).is_absolute() or not scenario_path.is_file():
        return
    src = (scenario_path.parent / ref.file).resolve()
    try:
        ref.file = os.path.relpath(src, out.parent.resolve())
    except ValueError:  # another drive
        ref.file = str(src)


def _cmd_check(args: argparse.Namespace) -> int:
    from app.io import load_plan, save_document
    from sim.check import check_plan, load_surface

    plan_doc = load_plan(args.plan)
    surface, note = None, "regions"
    if args.surface == "auto":
        surface, note = load_surface(plan_doc, Path(args.plan).parent, Path.cwd())
        if surface is None and note != "regions":
            print(f"  {note}; checking on the regions' prisms", file=sys.stderr)
    from sim.document import CheckSettings

    settings = CheckSettings(stance_control=args.stance, push_kind=args.push_kind,
                             early_touch=args.early_touch,
                             trunk_attitude=args.trunk_attitude,
                             swing_tracking=args.swing_tracking)  # fmt: skip
    result = check_plan(plan_doc, settings, motion=args.motion, surface=surface,
                        surface_note=note)  # fmt: skip
    out = Path(args.output) if args.output else Path(args.plan).with_suffix(".check.json")
    save_document(out, result)
    print(f"{out}: ok={result.ok} reached_goal={result.reached_goal} fell={result.fell} "
          f"(on {result.surface})")  # fmt: skip
    if result.reason:
        print(f"  {result.reason}")
    if args.trials:
        from sim.check import check_robustness

        rob = check_robustness(plan_doc, args.trials, args.push, motion=args.motion,
                               settings=settings, surface=surface, surface_note=note)  # fmt: skip
        print(f"  robustness: {rob.summary()}")
    return 0


def _cmd_studio(args: argparse.Namespace) -> int:
    from app.studio import run_studio

    run_studio(port=args.port, api_port=args.api_port, scenario=args.scenario, host=args.host)
    return 0


def _cmd_serve(args: argparse.Namespace) -> int:
    from app.server import run_server

    run_server(port=args.port, host=args.host, workers=args.workers, terrain_dirs=args.terrain_dir)
    return 0


def _cmd_scenarios(_args: argparse.Namespace) -> int:
    from terrains import scenarios

    for name in scenarios.names():
        print(name)
    return 0


def _cmd_schemas(args: argparse.Namespace) -> int:
    from app.io import SCHEMA_DIR, write_schemas

    for p in write_schemas(Path(args.dir) if args.dir else SCHEMA_DIR):
        print(p)
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from app.sweep.engine import run_sweep
    from app.sweep.spec import load_sweep

    if args.address and args.engine != "ray":
        raise ScenarioError("--address", "joins a Ray cluster: give --engine ray too")
    spec = load_sweep(args.spec)
    workers = args.workers or 1
    if args.plans_from and not Path(args.plans_from, "cases").is_dir():
        raise ScenarioError("--plans-from", f"{args.plans_from} is not a sweep's OUTDIR "
                            "(it has no cases/ folder)")  # fmt: skip
    s = run_sweep(spec, args.output, engine=args.engine, workers=workers,
                  address=args.address, base_dir=Path(args.spec).resolve().parent,
                  plans_from=args.plans_from)  # fmt: skip
    counts: dict[str, int] = {}
    for r in s.rows:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    print(
        f"{s.outdir}: {s.cases} cases ({s.ran} run now, {s.skipped} already done) in "
        f"{s.wall_s:.1f} s; rows: "
        + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        + f"; {s.outdir / 'results.csv'}, {s.outdir / 'report.html'}"
    )
    return 0


def _cmd_terrain(args: argparse.Namespace) -> int:
    from app.io import save_document
    from app.terrain import terrain_scenario

    out = Path(args.output)
    extra: dict = {} if args.min_height is None else {"min_height": args.min_height}
    scenario, conv = terrain_scenario(
        args.file,
        robot=args.robot,
        start=args.start,
        goal=args.goal,
        resolution=args.resolution,
        origin=args.origin,
        z_scale=args.z_scale,
        friction=args.friction,
        max_footsteps=args.max_footsteps,
        relative_to=out.parent,
        **extra,
    )
    save_document(out, scenario)
    seg, hm = conv.segmentation, conv.heightmap
    area = sum(r.area_xy for r in seg.regions)
    print(
        f"{out}: {len(seg.regions)} regions ({area:.2f} m^2) from {len(seg.patches)} planar "
        f"patches of a {hm.shape[1]} x {hm.shape[0]} grid at {1000 * hm.resolution:g} mm, "
        f"{scenario.max_footsteps} footsteps, segmented in {sum(seg.timings.values()):.2f} s"
        + (f"; dropped {seg.dropped['sliver']} slivers" if seg.dropped.get("sliver") else "")
        + (f", {seg.dropped['limit']} beyond 200 regions" if seg.dropped.get("limit") else "")
    )
    return 0


def _floats(n: int, what: str):
    """An argparse type: ``n`` comma-separated finite numbers (``what`` names them)."""

    def parse(text: str) -> tuple[float, ...]:
        parts = text.split(",")
        try:
            vals = tuple(float(v) for v in parts)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if len(vals) != n or not all(math.isfinite(v) for v in vals):
            raise argparse.ArgumentTypeError(f"expected {what} (finite numbers), got {text!r}")
        return vals

    return parse


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return v


def _push_speed(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= v <= 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1] m/s, got {v}")
    return v


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


def robots_ids() -> list[str]:
    import robots

    return list(robots.available())


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="legstudio",
        description="Footstep, gait and robust CoM planning for legged robots on rough terrain.",
    )
    sub = p.add_subparsers(dest="command", required=True)

    sp = sub.add_parser("plan", help="plan a scenario file (or built-in scenario name)")
    sp.add_argument("scenario", help="SCENARIO.json or a built-in name, e.g. flat-littledog")
    sp.add_argument("-o", "--output", help="plan file to write (default NAME.plan.json)")
    sp.add_argument("--no-motion", action="store_true", help="stage 1 only")
    sp.add_argument(
        "--fingerprint",
        metavar="FP.json",
        help="also write the plan's fingerprint (integer choices + footholds at 0.1 mm)",
    )
    sp.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    sp.set_defaults(func=_cmd_plan)

    sc = sub.add_parser("check", help="run a plan through MuJoCo physics")
    sc.add_argument("plan", help="PLAN.json")
    sc.add_argument("-o", "--output", help="check file to write (default PLAN.check.json)")
    sc.add_argument(
        "--motion", choices=("cwc", "zmp"), default="cwc", help="stage 2 or the ZMP baseline"
    )
    from sim.document import CheckSettings

    def setting(name: str) -> dict:
        """``choices`` and ``default`` of a :class:`CheckSettings` field (one source)."""
        field = CheckSettings.model_fields[name]
        return {"choices": typing.get_args(field.annotation), "default": field.default}

    sc.add_argument(
        "--stance",
        **setting("stance_control"),
        help="stance law: jt the planned forces with a least-squares correction, qp the stance "
        "force QP (friction cones, torque limits; docs/check.md)",
    )
    sc.add_argument(
        "--surface",
        choices=("auto", "regions"),
        default="auto",
        help="auto: on the scenario's source surface (legstudio terrain) when it has one and "
        "the file is found next to the plan or here; regions: on the regions' prisms",
    )
    sc.add_argument(
        "--trials",
        type=_positive_int,
        default=None,
        help="also run this many pushed starts and report how many pass",
    )
    sc.add_argument(
        "--push", type=_push_speed, default=0.05, help="initial trunk speed of a pushed start [m/s]"
    )
    sc.add_argument(
        "--push-kind",
        **setting("push_kind"),
        help="start: a pushed start's trunk velocity before the settle; walk: a 0.1 s shove "
        "on the trunk mid-walk giving the robot that speed (docs/check.md)",
    )
    sc.add_argument(
        "--early-touch",
        **setting("early_touch"),
        help="a swinging foot that touches the ground early: drive it on along its swing "
        "(default), or hold it where it touches (docs/check.md, 'Early touch-downs')",
    )
    sc.add_argument(
        "--trunk-attitude",
        **setting("trunk_attitude"),
        help="the trunk's attitude reference: level as planned (default), or turned against "
        "the swing legs' momentum and onto the plane of the feet (full), or one of them",
    )
    sc.add_argument(
        "--swing-tracking",
        **setting("swing_tracking"),
        help="a swinging foot's target: relative to the planned trunk (trunk, carrying the "
        "trunk's error), its world height (height) or its world position (world) at the "
        "measured trunk pose (docs/check.md, 'Swing tracking')",
    )
    sc.set_defaults(func=_cmd_check)

    ss = sub.add_parser("studio", help="the browser studio (and the REST API beside it)")
    ss.add_argument("--port", type=int, default=8080)
    ss.add_argument("--api-port", type=int, default=8000)
    ss.add_argument("--host", default="127.0.0.1")
    ss.add_argument(
        "--scenario",
        default="stepping_stones-littledog",
        help="a built-in scenario name or a SCENARIO.json file (e.g. a sweep's failed case)",
    )
    ss.set_defaults(func=_cmd_studio)

    sv = sub.add_parser("serve", help="the REST API alone")
    sv.add_argument("--port", type=int, default=8000)
    sv.add_argument("--host", default="127.0.0.1")
    sv.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="solver processes at once (default CPUs - 1)",
    )
    sv.add_argument(
        "--terrain-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder of terrain files POST /check may check plans on (by the file's name and "
        "SHA-256), besides the bundled examples and the files posted to POST /terrain; repeatable",
    )
    sv.set_defaults(func=_cmd_serve)

    sub.add_parser("scenarios", help="list built-in scenarios").set_defaults(func=_cmd_scenarios)
    sw = sub.add_parser("sweep", help="plan and check many scenarios (docs/sweeps.md)")
    sw.add_argument("spec", help="SWEEP.json (legstudio.sweep/1)")
    sw.add_argument("-o", "--output", required=True, help="OUTDIR (a rerun resumes it)")
    sw.add_argument("--engine", choices=("local", "ray"), default="local")
    sw.add_argument("--address", default=None, help="Ray cluster to join (auto, ray://H:10001)")
    sw.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="cases at once (default 1; a cluster runs one per CPU)",
    )
    sw.add_argument(
        "--plans-from",
        default=None,
        metavar="OUTDIR",
        help="a finished sweep of the same cases: check its plans instead of planning again "
        "(a case whose scenario differs is planned anew)",
    )
    sw.set_defaults(func=_cmd_sweep)
    st = sub.add_parser(
        "terrain", help="a heightmap or mesh as a scenario of convex regions (docs/terrain.md)"
    )
    st.add_argument("file", help="heightmap .npy / 16-bit .png (H[iy, ix]) or mesh .stl/.obj/.ply")
    st.add_argument("-o", "--output", required=True, help="SCENARIO.json to write")
    st.add_argument("--robot", required=True, choices=robots_ids(), help="built-in robot id")
    st.add_argument("--start", required=True, type=_floats(3, "X,Y,YAW"), help="X,Y,YAW [m, rad]")
    st.add_argument("--goal", required=True, type=_floats(3, "X,Y,YAW"), help="X,Y,YAW [m, rad]")
    st.add_argument(
        "--resolution",
        type=_positive_float,
        default=None,
        help="cell size [m] (required for a heightmap; a mesh's raster cell, default 0.01)",
    )
    st.add_argument(
        "--origin",
        type=_floats(2, "X,Y"),
        default=None,
        help="world X,Y of cell [0, 0] [m] (default 0,0; a mesh: its lower corner)",
    )
    st.add_argument(
        "--z-scale", type=_positive_float, default=0.001, help="16-bit PNG: [m] per count"
    )
    st.add_argument("--friction", type=_positive_float, default=1.0, help="mu of the regions")
    st.add_argument(
        "--min-height",
        type=float,
        default=None,
        help="surfaces below this are not steppable [m] (the floor under a course)",
    )
    st.add_argument(
        "--max-footsteps",
        type=_positive_int,
        default=None,
        help="horizon of stage 1 (default from the distance and the robot's reach)",
    )
    st.set_defaults(func=_cmd_terrain)
    sj = sub.add_parser("schemas", help="write the JSON schemas of the documents")
    sj.add_argument("--dir")
    sj.set_defaults(func=_cmd_schemas)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except LegstudioError as e:
        print(f"legstudio {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"legstudio {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
