"""terrains/builders.py: the detour terrain's known geometry (the others are exercised by the
built-in scenarios and the sweep families' hypothesis test, tests/app/test_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from terrains import builders


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_detour_puts_the_bridge_on_its_side(side):
    start, bridge, end = (np.array(r["vertices"]) for r in builders.detour(
        hole=0.7, bridge=0.5, side=side, width=2.0, scale=2.0))  # fmt: skip
    assert start[:, 0].max() == pytest.approx(1.2) and end[:, 0].min() == pytest.approx(2.6)
    assert bridge[:, 0].min() == pytest.approx(1.2) and bridge[:, 0].max() == pytest.approx(2.6)
    lo, hi = bridge[:, 1].min(), bridge[:, 1].max()
    assert hi - lo == pytest.approx(1.0)  # 0.5 m at scale 2
    assert (hi == pytest.approx(2.0)) if side > 0 else (lo == pytest.approx(-2.0))
    assert not (lo < 0.0 < hi)  # the straight walk (y = 0) crosses the hole
