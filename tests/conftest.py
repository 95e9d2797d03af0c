"""Shared test fixtures: the public instance folder (skip when absent) and the quick-mode switch."""

from __future__ import annotations

import os

import pytest

from instances import shared_instances_dir

#: NAVOPT_QUICK=1 (set by `make test`) shrinks run counts and sizes
QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")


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
