"""The floating-point pin of numerics/ is in effect wherever the suite runs (issue 17): the
same kernels on Intel and AMD, so results and the committed fingerprints agree."""

import platform

import numpy as np
import pytest

import numerics


@pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"), reason="x86-64 pin")
def test_kernels_are_pinned():
    rep = numerics.report()
    assert rep["mode"] == "pinned", rep
    assert rep["openblas_coretype"] == "Haswell"
    assert rep["numpy_simd"] != "X86_V4"
    assert all(lib["architecture"] == "Haswell" for lib in rep["openblas"]), rep
    assert all(lib["threads"] == 1 for lib in rep["openblas"]), rep


def test_report_is_json_ready():
    import json

    json.dumps(numerics.report())
    assert np.float64(1.0) + 1e-16 == 1.0  # plain IEEE double arithmetic
