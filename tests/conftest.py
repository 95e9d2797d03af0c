"""Shared test fixtures: the public instance folder (skip when absent) and the quick-mode switch."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

from instances import shared_instances_dir

#: NAVOPT_QUICK=1 (set by `make test`) shrinks run counts and sizes
QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")

# `make test` (CI) draws the same hypothesis examples on every run (tests fix their seeds, and so
# does the property search); a plain `pytest` run keeps exploring new examples
settings.register_profile("navopt-ci", derandomize=True, database=None)
if QUICK:
    settings.load_profile("navopt-ci")


@pytest.fixture(scope="session")
def shared_instances():
    """Path to ``../shared/instances``; skips the test with a reason where it is absent."""
    d = shared_instances_dir()
    if d is None:
        pytest.skip("public instances not found: ../shared/instances (or $NAVOPT_INSTANCES) is absent")
    return d


def installed(*modules: str) -> bool:
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in modules)
