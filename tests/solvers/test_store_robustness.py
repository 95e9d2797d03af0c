"""The result store survives what happens to files (issue 13 item 4): a 0-byte file is a new store
with a warning; a truncated, corrupted or non-SQLite file is a StoreError naming the file and the way
out; salvage_store saves the readable rows; concurrent compare() calls on one store claim runs, so
no run is done twice, and a dead claimant's runs are taken over."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest

from solvers import LinearProgram, compare
from solvers.compare.store import ResultStore, StoreError, salvage_store
from solvers.compare.workers import InlineExecutor


def _lp(k: float) -> LinearProgram:
    return LinearProgram(c=[1.0], A=[[1.0]], row_lower=[k], row_upper=[k + 1.0])


PROBLEMS = {f"lp{k}": _lp(float(k)) for k in range(6)}


class CountingExecutor(InlineExecutor):
    """The inline executor, counting the runs it does (and slowed so two calls overlap)."""

    def __init__(self, delay: float = 0.0):
        self.ran: list[str] = []
        self.delay = delay

    def map(self, tasks):
        for row in super().map(tasks):
            self.ran.append(row["key"])
            time.sleep(self.delay)
            yield row


def _filled_store(path, rows: int = 400) -> None:
    with ResultStore(path) as st:
        for i in range(rows):
            st.add({"key": f"k{i}", "instance": f"i{i}", "method": "m", "status": "optimal",
                    "objective": float(i), "message": "x" * 200})


def test_zero_byte_store_is_new_with_a_warning(tmp_path):
    p = tmp_path / "empty.sqlite"
    p.write_bytes(b"")
    with pytest.warns(UserWarning, match="0-byte"):
        st = ResultStore(p)
    assert len(st) == 0
    st.close()


@pytest.mark.parametrize("damage", ["truncated", "corrupted", "text", "other-db"])
def test_damaged_store_is_an_error_naming_file_and_way_out(tmp_path, damage):
    p = tmp_path / "runs.sqlite"
    if damage == "text":
        p.write_text("instance,method\nx,y\n")
    elif damage == "other-db":
        import sqlite3

        con = sqlite3.connect(p)
        con.execute("CREATE TABLE something (a)")
        con.commit()
        con.close()
    else:
        _filled_store(p)
        data = bytearray(p.read_bytes())
        if damage == "truncated":
            data = data[: len(data) // 2 + 100]
        else:
            for off in range(4096 + 16, len(data) - 4096, 997):
                data[off:off + 24] = b"\xff" * 24
        p.write_bytes(bytes(data))
    with pytest.raises(StoreError) as err:
        ResultStore(p)
    msg = str(err.value)
    assert str(p) in msg and "--store new.sqlite" in msg and "salvage_store" in msg
    with pytest.raises(StoreError):  # compare() says the same, not a raw sqlite3.DatabaseError
        compare({"a": _lp(1.0)}, ["highs"], store=p, executor="inline", progress=False)


def test_salvage_saves_the_readable_rows(tmp_path):
    p = tmp_path / "runs.sqlite"
    _filled_store(p)
    data = bytearray(p.read_bytes())
    data[len(data) // 2:len(data) // 2 + 64] = b"\x00" * 64  # one damaged page
    p.write_bytes(bytes(data))
    out = tmp_path / "recovered.sqlite"
    saved = salvage_store(p, out)
    assert 0 < saved <= 400
    with ResultStore(out) as st:
        assert len(st) == saved and st.integrity_ok()


def test_two_concurrent_compares_do_no_run_twice(tmp_path):
    p = tmp_path / "shared.sqlite"
    ResultStore(p).close()
    executors = [CountingExecutor(delay=0.15), CountingExecutor(delay=0.15)]
    tables: list = [None, None]

    def run(i):
        tables[i] = compare(PROBLEMS, ["highs"], store=ResultStore(p), executor=executors[i], progress=False)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
        time.sleep(0.05)
    for t in threads:
        t.join(120)
    ran = executors[0].ran + executors[1].ran
    assert len(ran) == len(set(ran)) == len(PROBLEMS), "a run was done twice or lost"
    for df in tables:
        assert df is not None and len(df) == len(PROBLEMS) and df.objective.notna().all()


def test_a_dead_claimants_runs_are_taken_over(tmp_path):
    p = tmp_path / "shared.sqlite"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    pid = int(dead.stdout)
    with ResultStore(p) as other:
        import socket

        other.owner = f"{socket.gethostname()}:{pid}:dead"
        # claim every run with a long lease, as a compare() that was then SIGKILLed would leave it
        from solvers.compare.core import plan_runs

        tasks, _ = plan_runs(PROBLEMS, ["highs"], repeats=1, seeds=None, time_limit=None, options={},
                             memory_limit_mb=None, grace=5.0)
        assert len(other.claim([t["key"] for t in tasks], lease=3600)) == len(PROBLEMS)
        other.owner = "closed-without-releasing"  # so close() leaves the dead process's claims
    import sqlite3

    con = sqlite3.connect(p)
    assert con.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == len(PROBLEMS)  # left behind
    con.close()
    with ResultStore(p) as st:
        assert len(st.claimed_by_others()) == 0  # a claim of a gone process does not count
    ex = CountingExecutor()
    df = compare(PROBLEMS, ["highs"], store=p, executor=ex, progress=False)
    assert len(ex.ran) == len(PROBLEMS) and df.objective.notna().all()


def test_a_live_claim_is_respected_until_its_lease_ends(tmp_path):
    p = tmp_path / "shared.sqlite"
    a, b = ResultStore(p), ResultStore(p)
    assert a.claim(["k1", "k2"]) == ["k1", "k2"]
    assert b.claim(["k1", "k2", "k3"]) == ["k3"]
    assert b.claimed_by_others() == {"k1", "k2"}
    a.add({"key": "k1", "instance": "i", "method": "m", "status": "optimal"})
    assert b.claimed_by_others() == {"k2"}
    a.claim(["k2"], lease=-1.0)  # an expired lease (a claimant that stopped renewing)
    assert b.claim(["k2"]) == ["k2"]
    a.close()
    b.close()
