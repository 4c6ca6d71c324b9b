"""The floating-point environment legstudio computes in: the same bits on every x86-64 CPU.

Why. The planner's answers depend on the last bits of its linear algebra wherever a problem
is degenerate or a decision sits on a threshold (a solver's stopping test, an interior-point
status, a MIP's search path). numpy and OpenBLAS pick their kernels at run time from the CPU,
and switching only OpenBLAS' kernels changed a stage-1 trot order and its MuJoCo verdict
(docs/design-notes.md, "kernels"; docs/reproducibility.md); an Intel Xeon with AVX-512 runs
other kernels again (numpy's ``X86_V4`` loops, OpenBLAS' ``SkylakeX``).

What. This module is imported first by every legstudio package and, before numpy is loaded:

* ``OPENBLAS_CORETYPE=Haswell`` (AVX2 + FMA kernels, present on every x86-64 CPU of the last
  decade; numpy's and scipy's bundled OpenBLAS both read it) -- the OpenBLAS counterpart of
  MKL's conditional numerical reproducibility (``MKL_CBWR=AVX2``);
* ``NPY_DISABLE_CPU_FEATURES`` = the AVX-512 groups, so numpy runs its AVX2 loops everywhere
  (naming a group the CPU lacks is accepted);
* one thread for OpenBLAS / OpenMP (a reduction split over threads is summed in another order).

MuJoCo, SCIP, Clarabel, pinocchio and cdd are compiled code without run-time kernel choice, so
with these inputs they compute the same bits. ``LEGSTUDIO_NATIVE_NUMERICS=1`` opts out (the
CPU's fastest kernels, results may then differ between machines). :func:`report` says what is
in effect; the plan's stats record it.
"""

from __future__ import annotations

import os
import platform
import sys

#: the environment pinned before numpy loads (see module docstring)
PINNED = {
    "OPENBLAS_CORETYPE": "Haswell",
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
}

_NATIVE = os.environ.get("LEGSTUDIO_NATIVE_NUMERICS", "") not in ("", "0")
#: whether numpy was already loaded when legstudio first ran (then the pin came too late)
LATE = "numpy" in sys.modules
#: the pin was already in the environment at start (inherited from a pinned parent process,
#: e.g. the REST job runner's fork server, which imports numpy before legstudio)
INHERITED = all(os.environ.get(k) == v for k, v in PINNED.items())

if not _NATIVE and not LATE and platform.machine().lower() in ("x86_64", "amd64"):
    os.environ.update(PINNED)


def report() -> dict:
    """What the numerics are: pinned or not, and why; numpy's active SIMD groups and the
    OpenBLAS libraries loaded (kernel family, threads)."""
    import numpy as np
    import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS, so it is reported too)

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats  # type: ignore
    except ImportError:  # pragma: no cover - other numpy layouts
        feats = {}
    groups = sorted(k for k, v in feats.items() if v and k.startswith("X86_V"))
    if _NATIVE:
        mode = "native (LEGSTUDIO_NATIVE_NUMERICS set)"
    elif LATE and not INHERITED:
        mode = "unpinned (numpy was imported before legstudio)"
    elif platform.machine().lower() not in ("x86_64", "amd64"):
        mode = f"native ({platform.machine()}: no pin defined)"
    else:
        mode = "pinned"
    try:
        from threadpoolctl import threadpool_info

        blas = [
            {"library": os.path.basename(i.get("filepath", "")),
             "architecture": i.get("architecture"), "threads": i.get("num_threads")}
            for i in threadpool_info() if i.get("internal_api") == "openblas"
        ]  # fmt: skip
    except Exception:  # pragma: no cover - threadpoolctl missing or failing
        blas = []
    return {
        "mode": mode,
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
        "numpy": np.__version__,
        "numpy_simd": groups[-1] if groups else "baseline",
        "openblas": blas,
    }


def pinned() -> bool:
    """True when the pin of this module is in effect."""
    return report()["mode"] == "pinned"
