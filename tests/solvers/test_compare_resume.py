"""A comparison killed with SIGKILL mid-sweep resumes: nothing finished is lost, changed or repeated."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from solvers.compare import compare
from solvers.compare.store import ResultStore

from .test_compare_models import picks

ROOT = Path(__file__).resolve().parents[2]
SWEEP = ("from tests.solvers.test_compare_models import picks; from solvers.compare import compare; "
         "compare(picks(8, delay=0.25), ['cheapest', 'first'], store={path!r}, workers=1, progress=False)")


def _stored(path) -> int:
    try:
        with sqlite3.connect(path, timeout=5) as db:
            return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:  # table not created yet
        return 0


def test_resume_after_sigkill_of_the_parent(tmp_path):
    path = str(tmp_path / "sweep.sqlite")
    proc = subprocess.Popen([sys.executable, "-c", SWEEP.format(path=path)], cwd=ROOT,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.monotonic() + 60
    while _stored(path) < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    with ResultStore(path) as st:
        assert st.integrity_ok()
        before = st.rows()
    assert 3 <= len(before) < 16, "the kill should land mid-sweep"

    df = compare(picks(8, delay=0.25), ["cheapest", "first"], store=path, workers=2, progress=False)
    assert len(df) == 16 and not df.duplicated(["instance", "method", "seed"]).any()
    assert set(df.status) == {"optimal", "feasible"}
    with ResultStore(path) as st:
        after = st.rows()
        assert len(after) == 16 and after.key.is_unique and st.integrity_ok()
    kept = after[after.key.isin(before.key)].reset_index(drop=True)
    pd.testing.assert_frame_equal(kept, before)  # rows before the kill: all present, byte-identical
