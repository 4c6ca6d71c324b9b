"""Loaded by pytest before any test module: pin the floating-point kernels (numerics/) before
a test file imports numpy itself, so the suite computes the same bits on every CPU; and run
hypothesis derandomized (the same examples on every run and machine, no example database), so
a property test decides a run the same way everywhere (issue 17). ``HYPOTHESIS_PROFILE=explore``
searches with fresh random examples instead."""

import numerics  # noqa: F401  (first: before anything imports numpy)

# isort: split
import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(scope="module")
def browser():
    """Headless Debian Chromium through Playwright (no browser download), one per test module:
    the browser tests of tests/browser/ and tests/app/ share it."""
    from tests.browser.test_studio_browser import ARGS, CHROMIUM

    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()
