"""Undo and redo of scenario edits: a bounded history of scenario documents (pure).

The studio records the document an edit replaces (a typed :class:`planner.scenario.Scenario`,
immutable in use), with what the edit was ("region edit", "goal", "setting"). Undo brings back
the last one and keeps the current for Redo; a new edit drops what could be redone, as in
every editor. Edits of one control in quick succession (a tilt slider dragged, a number typed
digit by digit) are one step: same ``key`` within :attr:`History.merge_s` seconds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from planner.scenario import Scenario

#: how many edits can be undone
HISTORY_LIMIT = 100
#: edits of one control closer than this are one undo step [s]
MERGE_S = 1.0


@dataclass
class History:
    """The undo and redo stacks of one document.

    Attributes:
        limit: the most edits kept (the oldest go first).
        merge_s: [s] edits with the same key closer than this are one step.
    """

    limit: int = HISTORY_LIMIT
    merge_s: float = MERGE_S
    _undo: list[tuple[Scenario, str]] = field(default_factory=list)
    _redo: list[tuple[Scenario, str]] = field(default_factory=list)
    _last: tuple[str, float] | None = None  # (key, time.monotonic()) of the last edit

    def record(
        self, before: Scenario, what: str, key: str | None = None, now: float | None = None
    ) -> None:
        """An edit (``what``) replaced ``before``. With the ``key`` of the last edit, less
        than :attr:`merge_s` after it, it joins that step (its ``before`` is kept)."""
        now = time.monotonic() if now is None else now
        self._redo.clear()
        last, self._last = self._last, (None if key is None else (key, now))
        if key is not None and last is not None and last[0] == key and self._undo:
            if now - last[1] <= self.merge_s:
                return
        self._undo.append((before, what))
        del self._undo[: -self.limit]

    def undo(self, current: Scenario) -> tuple[Scenario, str] | None:
        """The document before the last edit and what it was (None: nothing to undo);
        ``current`` is kept for :meth:`redo`."""
        if not self._undo:
            return None
        before, what = self._undo.pop()
        self._redo.append((current, what))
        self._last = None
        return before, what

    def redo(self, current: Scenario) -> tuple[Scenario, str] | None:
        """The document the last undo replaced (None: nothing to redo); ``current`` goes
        back on the undo stack."""
        if not self._redo:
            return None
        after, what = self._redo.pop()
        self._undo.append((current, what))
        self._last = None
        return after, what

    def clear(self) -> None:
        """A new document: nothing to undo or redo."""
        self._undo.clear()
        self._redo.clear()
        self._last = None

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def undo_what(self) -> str | None:
        """What :meth:`undo` would undo ("region edit"), None if nothing."""
        return self._undo[-1][1] if self._undo else None

    def redo_what(self) -> str | None:
        return self._redo[-1][1] if self._redo else None
