"""Loaded by pytest before any test module: pin the floating-point kernels (numerics/) before
a test file imports numpy itself, so the suite computes the same bits on every CPU."""

import numerics  # noqa: F401
