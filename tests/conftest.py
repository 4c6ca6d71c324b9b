"""Loaded by pytest before any test module: pin the floating-point kernels (numerics/) before
a test file imports numpy itself, so the suite computes the same bits on every CPU; and run
hypothesis derandomized (the same examples on every run and machine, no example database), so
a property test decides a run the same way everywhere (issue 17). ``HYPOTHESIS_PROFILE=explore``
searches with fresh random examples instead."""

import numerics  # noqa: F401  (first: before anything imports numpy)

# isort: split
import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
