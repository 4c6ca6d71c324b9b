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


@pytest.fixture(scope="session", autouse=True)
def _builtin_plans_folder(tmp_path_factory, worker_id):
    """The run's folder of shared built-in plans (tests/builtin_plans.py): under xdist the
    parent of the worker's temporary folder, which the run's workers share."""
    from tests import builtin_plans

    base = tmp_path_factory.getbasetemp()
    builtin_plans.FOLDER = (base if worker_id == "master" else base.parent) / "builtin-plans"


@pytest.fixture(scope="module")
def _chromium():
    """Headless Debian Chromium through Playwright (no browser download), one per test module:
    the browser tests of tests/browser/ and tests/app/ share it."""
    from tests.browser.test_studio_browser import ARGS, CHROMIUM

    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


#: every wait and action of a browser test: software WebGL on a loaded 2-core CI machine can
#: keep a page from answering a click for well over Playwright's default 30 s
ACTION_TIMEOUT_MS = 90_000


class Pages:
    """The browser as a test sees it: every page a test opened is closed when the test ends,
    passed or not. (CI, 2026-12-18: a click timed out, and the pages the failed test left open
    went on drawing with software WebGL, starving the six browser tests after it on that worker
    until each timed out too.) Actions wait ACTION_TIMEOUT_MS, as the tests' explicit waits do."""

    def __init__(self, browser) -> None:
        self._browser = browser
        self.opened: list = []

    def new_page(self, **kwargs):
        page = self._browser.new_page(**kwargs)
        page.set_default_timeout(ACTION_TIMEOUT_MS)
        self.opened.append(page)
        return page

    def close(self) -> None:
        for page in self.opened:
            if not page.is_closed():
                page.close()


@pytest.fixture
def browser(_chromium):
    pages = Pages(_chromium)
    yield pages
    pages.close()
