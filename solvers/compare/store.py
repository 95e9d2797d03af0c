"""A crash-safe store of comparison rows: one SQLite file, one committed transaction per finished run.

:func:`solvers.compare` writes every row here the moment its run finishes, and on a second call with
the same store skips every run whose row is already present.  SQLite's write-ahead log makes each
row's ``INSERT`` atomic: a process killed at any instant (``SIGKILL`` included) leaves every committed
row intact and no half-written one; the row key is the table's primary key, so a row is never
stored twice.

Examples
--------
>>> store = ResultStore(":memory:")
>>> store.add({"key": "k1", "instance": "tiny", "method": "highs", "status": "OPTIMAL", "objective": 2.0})
True
>>> store.add({"key": "k1", "instance": "tiny", "method": "highs", "status": "OPTIMAL", "objective": 2.0})
False
>>> sorted(store.done_keys()), len(store)
(['k1'], 1)
>>> store.rows()[["instance", "method", "status", "objective"]].to_dict("records")
[{'instance': 'tiny', 'method': 'highs', 'status': 'OPTIMAL', 'objective': 2.0}]
"""

from __future__ import annotations

import json
import sqlite3
import threading
from pathlib import Path
from typing import Any, Iterable, Mapping

__all__ = ["ResultStore", "ROW_COLUMNS", "open_store"]

#: (column, SQLite type) of every stored row, in table order
ROW_COLUMNS: tuple[tuple[str, str], ...] = (
    ("key", "TEXT PRIMARY KEY"),
    ("instance", "TEXT"),
    ("method", "TEXT"),
    ("seed", "INTEGER"),
    ("status", "TEXT"),
    ("objective", "REAL"),
    ("bound", "REAL"),
    ("gap", "REAL"),
    ("known_optimum", "REAL"),
    ("sense", "TEXT"),
    ("method_kind", "TEXT"),
    ("problem_type", "TEXT"),
    ("compile_seconds", "REAL"),
    ("solve_seconds", "REAL"),
    ("verify_seconds", "REAL"),
    ("seconds", "REAL"),
    ("peak_memory_mb", "REAL"),
    ("time_limit", "REAL"),
    ("options", "TEXT"),
    ("versions", "TEXT"),
    ("message", "TEXT"),
    ("metrics", "TEXT"),
    ("worker", "TEXT"),
    ("finished_at", "TEXT"),
)
_NAMES = tuple(c for c, _ in ROW_COLUMNS)


class ResultStore:
    """Comparison rows in a SQLite file (or ``":memory:"``), each committed as it arrives.

    Parameters
    ----------
    path : str or Path
        The database file; created with its table when absent.  ``":memory:"`` keeps rows in memory.

    Notes
    -----
    The file uses SQLite's write-ahead log (``journal_mode=WAL``) with ``synchronous=NORMAL``: a
    committed row survives the death of the writing process at any moment; only a power failure can
    lose the last few commits, never corrupt the file.  Rows are keyed by ``key`` (a digest of
    instance, method, seed, time limit and options, see :func:`solvers.compare.run_key`);
    :meth:`add` ignores a key that is already stored.
    """

    def __init__(self, path: str | Path):
        self.path = str(path)
        if self.path != ":memory:":
            Path(self.path).parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.path, timeout=30.0, check_same_thread=False, isolation_level=None)
        if self.path != ":memory:":
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
        cols = ", ".join(f"{c} {t}" for c, t in ROW_COLUMNS)
        self._db.execute(f"CREATE TABLE IF NOT EXISTS runs ({cols})")
        have = {r[1] for r in self._db.execute("PRAGMA table_info(runs)")}
        for c, t in ROW_COLUMNS:  # a store written before a column existed gets it (empty) on open
            if c not in have:
                self._db.execute(f"ALTER TABLE runs ADD COLUMN {c} {t}")
        self._db.execute("CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT)")

    # --- rows ---------------------------------------------------------------------------------
    def add(self, row: Mapping[str, Any]) -> bool:
        """Store one finished run in its own transaction; False when its key is already stored."""
        if not row.get("key"):
            raise ValueError("row['key'] is required")
        values = [_sql_value(row.get(c)) for c in _NAMES]
        marks = ", ".join("?" * len(_NAMES))
        with self._lock:
            cur = self._db.execute(f"INSERT OR IGNORE INTO runs ({', '.join(_NAMES)}) VALUES ({marks})", values)
        return cur.rowcount == 1

    def done_keys(self) -> set[str]:
        """Keys of every stored row."""
        with self._lock:
            return {k for (k,) in self._db.execute("SELECT key FROM runs")}

    def __len__(self) -> int:
        with self._lock:
            return int(self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def rows(self, keys: Iterable[str] | None = None):
        """The stored rows as a pandas DataFrame (in insertion order), optionally only ``keys``."""
        import pandas as pd

        with self._lock:
            records = self._db.execute(f"SELECT {', '.join(_NAMES)} FROM runs ORDER BY rowid").fetchall()
        df = pd.DataFrame.from_records(records, columns=list(_NAMES))
        if keys is not None:
            df = df[df.key.isin(set(keys))].reset_index(drop=True)
        for c in ("objective", "bound", "gap", "known_optimum", "compile_seconds", "solve_seconds",
                  "verify_seconds", "seconds", "peak_memory_mb", "time_limit"):
            df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
        df["seed"] = df["seed"].astype("Int64")
        df["metrics"] = [json.loads(m) if isinstance(m, str) and m else {} for m in df["metrics"]]
        return df

    # --- metadata (machine, versions, the call) ----------------------------------------------
    def set_meta(self, name: str, value: Any) -> None:
        """Store ``value`` (JSON-serialisable) under ``name``, replacing an older value."""
        with self._lock:
            self._db.execute("INSERT OR REPLACE INTO meta (name, value) VALUES (?, ?)",
                             (name, json.dumps(value, default=str)))

    def meta(self) -> dict[str, Any]:
        """Every metadata entry."""
        with self._lock:
            return {k: json.loads(v) for k, v in self._db.execute("SELECT name, value FROM meta")}

    # --- export -------------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        """Write every row to a CSV file; returns its path."""
        df = self.rows()
        df["metrics"] = [json.dumps(m, sort_keys=True) for m in df["metrics"]]
        df.to_csv(path, index=False)
        return Path(path)

    def to_parquet(self, path: str | Path) -> Path:
        """Write every row to a Parquet file (needs ``pyarrow`` or ``fastparquet``); returns its path.

        Raises
        ------
        ImportError
            Neither Parquet engine is installed.
        """
        import importlib.util

        if importlib.util.find_spec("pyarrow") is None and importlib.util.find_spec("fastparquet") is None:
            raise ImportError("Parquet export needs pyarrow (pip install pyarrow) or fastparquet")
        df = self.rows()
        df["metrics"] = [json.dumps(m, sort_keys=True) for m in df["metrics"]]  # Parquet takes no empty structs
        df.to_parquet(path, index=False)
        return Path(path)

    def integrity_ok(self) -> bool:
        """True when SQLite's ``PRAGMA integrity_check`` finds the file sound."""
        with self._lock:
            return self._db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"

    def close(self) -> None:
        """Close the connection (rows are already committed)."""
        with self._lock:
            self._db.close()

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"ResultStore({self.path!r}, rows={len(self)})"


def open_store(store: "str | Path | ResultStore | None") -> ResultStore:
    """A :class:`ResultStore` from a path, an existing store, or None (an in-memory store)."""
    if isinstance(store, ResultStore):
        return store
    if store is None:
        return ResultStore(":memory:")
    if isinstance(store, (str, Path)):
        return ResultStore(store)
    raise TypeError(f"store must be a path, a ResultStore or None, got {type(store).__name__}")


def _sql_value(v: Any) -> Any:
    if v is None or isinstance(v, (str, int, float)):
        if isinstance(v, bool):
            return int(v)
        return v
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, sort_keys=True, default=str)
    try:  # numpy scalars
        return v.item()
    except AttributeError:
        return str(v)
