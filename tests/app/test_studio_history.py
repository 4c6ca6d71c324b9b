"""Undo / redo of scenario edits (app/studio/history.py) and the start/goal stance check
(app/studio/poses.py): pure, no server."""

from __future__ import annotations

import robots
from app.io import parse_scenario
from app.studio.history import History
from app.studio.poses import feet_off_regions, stance_message
from terrains import scenarios


def docs(n: int):
    """``n`` scenarios told apart by their goal x [m]."""
    base = scenarios.load("flat-littledog")
    return [parse_scenario(dict(base, goal={"xy": [0.1 * k, 0.0], "yaw": 0.0})) for k in range(n)]


def test_undo_and_redo_walk_back_and_forth_through_the_edits():
    a, b, c = docs(3)
    h = History()
    assert not h.can_undo and not h.can_redo and h.undo(a) is None and h.redo(a) is None
    h.record(a, "goal move", now=0.0)  # a -> b
    h.record(b, "region add", now=5.0)  # b -> c
    assert h.undo_what() == "region add" and h.redo_what() is None
    assert h.undo(c) == (b, "region add")
    assert h.can_undo and h.can_redo and h.redo_what() == "region add"
    assert h.undo(b) == (a, "goal move")
    assert not h.can_undo and h.undo(a) is None
    assert h.redo(a) == (b, "goal move")
    assert h.redo(b) == (c, "region add")
    assert not h.can_redo and h.undo_what() == "region add"


def test_a_new_edit_drops_what_could_be_redone():
    a, b, c = docs(3)
    h = History()
    h.record(a, "goal move", now=0.0)
    assert h.undo(b) == (a, "goal move") and h.can_redo
    h.record(a, "start move", now=1.0)  # a -> c, another branch
    assert not h.can_redo and h.undo(c) == (a, "start move")


def test_quick_edits_of_one_control_are_one_step():
    a, b, c, d = docs(4)
    h = History(merge_s=1.0)
    h.record(a, "region edit", key="region 0 pose", now=0.0)  # a slider dragged …
    h.record(b, "region edit", key="region 0 pose", now=0.4)
    h.record(c, "region edit", key="region 0 pose", now=0.8)
    assert h.undo(d) == (a, "region edit") and not h.can_undo  # … is one undo step
    h.clear()
    h.record(a, "region edit", key="region 0 pose", now=0.0)
    h.record(b, "region edit", key="region 0 pose", now=2.0)  # after a pause: two steps
    h.record(c, "region edit", key="region 1 pose", now=2.1)  # another control: a step
    assert [h.undo(d), h.undo(c), h.undo(b)] == [
        (c, "region edit"),
        (b, "region edit"),
        (a, "region edit"),
    ]
    h.clear()
    h.record(a, "region edit", key="k", now=0.0)
    h.undo(b)
    h.redo(a)
    h.record(b, "region edit", key="k", now=0.1)  # after an undo: never merged into it
    assert h.undo(c) == (b, "region edit")


def test_the_history_is_bounded_and_cleared_by_a_new_document():
    many = docs(7)
    h = History(limit=3)
    for k, d in enumerate(many[:-1]):
        h.record(d, f"edit {k}", now=float(k))
    got = []
    cur = many[-1]
    while (step := h.undo(cur)) is not None:
        cur = step[0]
        got.append(step[1])
    assert got == ["edit 5", "edit 4", "edit 3"]  # the oldest went first
    h.clear()
    assert not h.can_undo and not h.can_redo


def test_the_stance_check_names_the_field_and_the_feet_off_the_regions():
    sc = parse_scenario(scenarios.load("stepping_stones-littledog"))
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    assert feet_off_regions(robot, regions, sc.start.xy, sc.start.yaw) == []
    off = feet_off_regions(robot, regions, (sc.start.xy[0], sc.start.xy[1] + 5.0), 0.0)
    assert sorted(leg for leg, _ in off) == sorted(robot.leg_names)
    leg, p = off[0]
    assert stance_message("goal", "y", off[:1]) == (
        f"goal y: foot {leg} at ({p[0]:.2f}, {p[1]:.2f}) is off every region"
    )
    assert stance_message("start", None, []) == ""
    many = stance_message("start", None, off)
    assert many.startswith("start: feet ") and many.endswith(" are off every region")
