"""Test-session settings: the contact tables that the tests build are cached in a folder of the session.

Runs of the same scenario in one session then build their table once, and the user's own cache
(:mod:`vtsim.geometry.table_cache`) is neither read nor filled. Set ``VTSIM_CACHE_DIR`` to use (and keep) a folder of
your own.
"""
import os
import shutil
import tempfile

import pytest


@pytest.fixture(scope="session", autouse=True)
def _session_table_cache():
    if os.environ.get("VTSIM_CACHE_DIR"):
        yield
        return
    folder = tempfile.mkdtemp(prefix="vtsim-test-cache-")
    os.environ["VTSIM_CACHE_DIR"] = folder  # also seen by the subprocesses that tests start
    try:
        yield
    finally:
        os.environ.pop("VTSIM_CACHE_DIR", None)
        shutil.rmtree(folder, ignore_errors=True)
