"""Where the runs of a comparison happen: in this process, in isolated local worker processes, or on a
Dask cluster — the same task, the same row, whichever executor runs it (tasks and rows: :mod:`.tasks`).

Isolation
    :class:`WorkerProcess` is a separate Python interpreter (a fresh ``subprocess``, never a fork:
    cvxpy/OpenBLAS and ``fork`` do not mix) that runs one task at a time with ``OPENBLAS_NUM_THREADS=1``
    and, when asked, an address-space limit.  A task that gives no answer within its time limit plus a
    grace period is killed with ``SIGKILL``; a task that kills the interpreter (a native segfault, an
    out-of-memory abort, ``os._exit``) becomes an ``ERROR`` row naming the signal or exit code with
    the tail of the worker's stderr.  The worker is then restarted and the sweep goes on.
Executors
    :class:`InlineExecutor` (this process, no isolation: for doctests and debugging),
    :class:`LocalExecutor` (one isolated worker per core, the default), :class:`DaskExecutor` (each
    Dask worker drives isolated worker processes of its own, so isolation holds on a cluster too).
"""

from __future__ import annotations

import os
import pickle
import queue
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Iterable, Iterator

import solvers.solving  # noqa: F401  (the worker warms its imports once, before any task)

from ..registry import all_backends, split_method
from .tasks import DEFAULT_GRACE, HEADER, STARTUP_TIMEOUT, error_row, make_task, run_task  # noqa: F401  (make_task: doctests)

__all__ = ["WorkerProcess", "InlineExecutor", "LocalExecutor", "DaskExecutor", "make_executor", "worker_environment",
           "worker_main"]


# ----------------------------------------------------------------------------------------------
# the isolated worker process
# ----------------------------------------------------------------------------------------------
def worker_main() -> None:  # pragma: no cover - runs in the child interpreter
    """Loop of a worker interpreter: read a pickled task on stdin, write the pickled row back."""
    try:  # die with the parent (Linux), so a killed sweep leaves no orphan solver behind
        import ctypes

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)
    except Exception:
        pass
    proto_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # solver chatter on fd 1 (sys.stdout too) goes to the worker's stderr, never into the protocol
    import faulthandler

    faulthandler.register(signal.SIGUSR1, file=sys.stderr, all_threads=False)  # where a hung run is stuck
    proto_in = sys.stdin.buffer

    while True:
        head = proto_in.read(HEADER.size)
        if len(head) < HEADER.size:
            return
        (n,) = HEADER.unpack(head)
        task = pickle.loads(proto_in.read(n))
        sys.stderr.write(f"--- task {task['key']} {task['instance']} {task['method']}\n")
        sys.stderr.flush()
        try:  # unpickling may import the model's module: not part of the run's time
            problem = pickle.loads(task["problem"])
        except BaseException as exc:  # noqa: BLE001
            _send(proto_out, error_row(task, f"the problem could not be unpickled: {type(exc).__name__}: {exc}"))
            continue
        _warm_up(task.get("method_name") or task["method"])
        _send(proto_out, _STARTED)
        try:
            row = run_task(task, problem)
        except BaseException as exc:  # noqa: BLE001 - a row is always sent back
            row = error_row(task, f"{type(exc).__name__}: {exc}")
        try:
            _send(proto_out, row)
        except Exception as exc:
            _send(proto_out, error_row(task, f"row could not be pickled: {exc}"))


_STARTED = "started"


_WARM: set[str] = set()


def _warm_up(method: str) -> None:
    """Import the back-end of ``method`` and its native packages (pyomo takes seconds): import time is
    not the run's time."""
    import importlib


    base, _ = split_method(method)
    if base in _WARM:
        return
    _WARM.add(base)
    for b in all_backends():
        if b.name == base and b.installed:
            try:
                for mod in (*b.requires, b.function.split(":")[0]):
                    importlib.import_module(mod)
            except Exception:  # the run itself reports what is wrong
                pass


def _send(out, obj) -> None:
    data = pickle.dumps(obj)
    out.write(HEADER.pack(len(data)) + data)
    out.flush()


class _Timeout(Exception):
    pass


def _signal_name(code: int) -> str:
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


def worker_environment() -> dict[str, str]:
    """The environment of a worker: this one, one BLAS thread, the parent's import path, no display."""
    env = dict(os.environ)
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", MPLBACKEND="Agg",
               PYTHONUNBUFFERED="1")
    paths = [p if p else os.getcwd() for p in sys.path]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    return env


class WorkerProcess:
    """One isolated worker interpreter, restarted whenever a run kills it.

    :meth:`run` sends a task and waits for its row until the task's deadline (time limit × 1.1 plus
    the grace period; no deadline without a time limit); a worker that misses it is killed and the
    task becomes an ``ERROR`` row, as does a task during which the worker died (see
    :class:`LocalExecutor` for an example).
    """

    def __init__(self):
        self._proc: subprocess.Popen | None = None
        self._stderr = None

    def start(self) -> None:
        """Start the interpreter now (otherwise the first :meth:`run` starts it)."""
        if not self._alive():
            self.kill()
            self._start()

    def _start(self) -> None:
        self._stderr = tempfile.TemporaryFile()
        self._proc = subprocess.Popen(
            [sys.executable, "-c", "from solvers.compare.workers import worker_main; worker_main()"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, env=worker_environment(),
            close_fds=True)

    @property
    def pid(self) -> int | None:
        """Process id of the current interpreter (None before the first run)."""
        return None if self._proc is None else self._proc.pid

    def _alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def _stderr_tail(self, start: int, keep: int | None = 600) -> str:
        try:
            self._stderr.seek(0, 2)
            end = self._stderr.tell()
            self._stderr.seek(start if keep is None else max(start, end - 2 * keep))
            text = " ".join(self._stderr.read().decode("utf-8", "replace").split())
            return text if keep is None else text[-keep:]
        except (OSError, ValueError):
            return ""

    def _read(self, n: int, deadline: float | None) -> bytes:
        fd = self._proc.stdout.fileno()
        buf = bytearray()
        while len(buf) < n:
            timeout = None if deadline is None else deadline - time.monotonic()
            if timeout is not None and timeout <= 0:
                raise _Timeout
            ready, _, _ = select.select([fd], [], [], timeout)
            if not ready:
                raise _Timeout
            chunk = os.read(fd, n - len(buf))
            if not chunk:
                raise EOFError
            buf += chunk
        return bytes(buf)

    def _traceback_of_hung_run(self, err_start: int) -> str:
        """Ask the hung worker for its Python traceback (faulthandler on SIGUSR1); '' if none comes."""
        try:
            os.kill(self._proc.pid, signal.SIGUSR1)
        except OSError:
            return ""
        for _ in range(20):
            time.sleep(0.05)
            text = self._stderr_tail(err_start, keep=None)
            if "most recent call first" in text:
                dump = text[text.rindex("most recent call first"):]
                frames = [f.strip() for f in dump.split("File ")[1:4]]
                return "; stuck in: " + " <- ".join(frames) if frames else ""
        return ""

    def _receive(self, deadline: float | None):
        (n,) = HEADER.unpack(self._read(HEADER.size, deadline))
        return pickle.loads(self._read(n, None if deadline is None else max(deadline, time.monotonic() + 30)))

    def run(self, task: dict) -> dict:
        """Run one task in the worker; always returns a row."""
        data = pickle.dumps(task)
        for attempt in range(2):
            if not self._alive():
                self.kill()
                self._start()
            try:
                self._stderr.seek(0, 2)
                err_start = self._stderr.tell()
                self._proc.stdin.write(HEADER.pack(len(data)) + data)
                self._proc.stdin.flush()
                break
            except (BrokenPipeError, OSError):
                if attempt:
                    return error_row(task, "could not start a worker process: " + self._stderr_tail(0))
        t0 = time.monotonic()
        limit = task.get("time_limit")
        grace = task.get("grace", DEFAULT_GRACE)
        worker = f"{socket.gethostname()}:{self._proc.pid}"
        phase = "start"
        try:  # the worker acknowledges once it has started (imports done, problem unpickled)
            first = self._receive(t0 + STARTUP_TIMEOUT)
            if first != _STARTED:
                return first
            phase = "run"
            t0 = time.monotonic()
            deadline = None if limit is None else t0 + 1.1 * limit + grace
            return self._receive(deadline)
        except _Timeout:
            where = self._traceback_of_hung_run(err_start)
            self.kill()
            if phase == "start":
                return error_row(task, f"killed: the worker did not start within {STARTUP_TIMEOUT:g} s",
                                 time.monotonic() - t0, worker)
            return error_row(task, f"killed after {time.monotonic() - t0:.1f} s: no answer within the time "
                                   f"limit {limit:g} s plus grace {grace:g} s" + where, time.monotonic() - t0,
                             worker)
        except (EOFError, OSError, pickle.UnpicklingError) as exc:
            try:
                code = self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.kill()
                code = -signal.SIGKILL
            tail = self._stderr_tail(err_start)
            reason = _signal_name(code) if isinstance(exc, EOFError) else f"{type(exc).__name__}: {exc}"
            msg = f"worker process died during the run ({reason})"
            if code == -signal.SIGKILL and task.get("memory_limit_mb"):
                msg += " — possibly out of memory"
            if tail:
                msg += f"; stderr: {tail}"
            self.kill()
            return error_row(task, msg, time.monotonic() - t0, worker)

    def kill(self) -> None:
        """Kill the interpreter (if running) and release its pipes."""
        p, self._proc = self._proc, None
        if p is not None:
            if p.poll() is None:
                p.kill()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:  # pragma: no cover
                pass
            for f in (p.stdin, p.stdout):
                try:
                    f.close()
                except OSError:
                    pass
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None

    close = kill

    def __enter__(self) -> "WorkerProcess":
        return self

    def __exit__(self, *exc) -> None:
        self.kill()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.kill()
        except Exception:
            pass


# ----------------------------------------------------------------------------------------------
# executors
# ----------------------------------------------------------------------------------------------
class InlineExecutor:
    """Runs every task in this process, one after the other: no isolation, no kill on hang.

    For doctests, debugging (breakpoints work) and sweeps of trusted, tiny runs.
    """
    workers = 1

    def map(self, tasks: Iterable[dict]) -> Iterator[dict]:
        """Yield the row of each task as it finishes."""
        for task in tasks:
            yield run_task(task)

    def __repr__(self) -> str:
        return "InlineExecutor()"


class LocalExecutor:
    """Runs tasks in ``workers`` isolated local worker processes (default: every core).

    Parameters
    ----------
    workers : int, optional
        Number of worker processes; default ``os.cpu_count()``.
    keep_alive : bool
        Keep the worker processes between calls of :meth:`map` (saves their start-up, about a second,
        in notebooks that compare again and again); :meth:`close` ends them.  Default: each call
        starts and ends its own.

    Examples
    --------
    >>> import pickle
    >>> from solvers import LinearProgram
    >>> lp = pickle.dumps(LinearProgram(c=[1.0], A=[[1.0]], row_lower=[2.0], row_upper=[3.0]))
    >>> with LocalExecutor(1, keep_alive=True) as ex:
    ...     rows = list(ex.map([make_task("a", "tiny", lp, "highs"), make_task("b", "tiny", lp, "highs")]))
    >>> [r["status"] for r in rows], rows[0]["worker"] == rows[1]["worker"]  # one process ran both
    (['optimal', 'optimal'], True)
    """

    def __init__(self, workers: int | None = None, keep_alive: bool = False):
        if workers is not None and (not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.keep_alive = bool(keep_alive)
        self._pool: list[WorkerProcess] = []

    def map(self, tasks: Iterable[dict]) -> Iterator[dict]:
        """Yield the row of each task as it finishes (in completion order)."""
        tasks = list(tasks)
        if not tasks:
            return
        todo: queue.Queue = queue.Queue()
        for t in tasks:
            todo.put(t)
        done: queue.Queue = queue.Queue()
        stop = threading.Event()
        count = min(self.workers, len(tasks))
        while len(self._pool) < count:  # started from this thread: they die with the process, not a thread
            w = WorkerProcess()
            w.start()
            self._pool.append(w)
        handles = self._pool[:count]

        def drive(w: WorkerProcess) -> None:
            try:
                while not stop.is_set():
                    try:
                        t = todo.get_nowait()
                    except queue.Empty:
                        return
                    done.put(w.run(t))
            except BaseException as exc:  # pragma: no cover - never lose the thread silently
                done.put(exc)

        threads = [threading.Thread(target=drive, args=(w,), daemon=True, name=f"navopt-worker-{i}")
                   for i, w in enumerate(handles)]
        for th in threads:
            th.start()
        finished = False
        try:
            for _ in range(len(tasks)):
                item = done.get()
                if isinstance(item, BaseException):
                    raise item
                yield item
            finished = True
        finally:
            stop.set()
            if not (finished and self.keep_alive):
                self.close()

    def close(self) -> None:
        """End every worker process."""
        pool, self._pool = self._pool, []
        for w in pool:
            w.kill()

    def __enter__(self) -> "LocalExecutor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self.workers})"


_local = threading.local()


def _dask_run(task: dict) -> dict:
    """Run a task on a Dask worker, in an isolated worker process that this thread keeps."""
    w = getattr(_local, "worker", None)
    if w is None:
        w = _local.worker = WorkerProcess()
    return w.run(task)


class DaskExecutor:
    """Runs tasks on a Dask cluster: each Dask worker thread drives an isolated worker process.

    Parameters
    ----------
    cluster : str or distributed.Client or distributed cluster
        A scheduler address (``"tcp://scheduler:8786"``), a ``distributed.Client`` or a cluster object
        such as ``distributed.LocalCluster``.  Rows come back to the caller, which stores them.
    """

    def __init__(self, cluster: Any):
        self.cluster = cluster

    def _client(self):
        from distributed import Client

        if isinstance(self.cluster, Client):
            return self.cluster, False
        return Client(self.cluster), True

    @property
    def workers(self) -> int:
        client, own = self._client()
        try:
            return max(1, sum(client.nthreads().values()))
        finally:
            if own:
                client.close()

    def map(self, tasks: Iterable[dict]) -> Iterator[dict]:
        """Yield the row of each task as it finishes (in completion order)."""
        from distributed import as_completed

        tasks = list(tasks)
        if not tasks:
            return
        client, own = self._client()
        try:
            futures = {client.submit(_dask_run, t, key=f"navopt-{t['key']}-{time.monotonic_ns()}", pure=False): t
                       for t in tasks}
            for fut in as_completed(futures):
                try:
                    yield fut.result()
                except Exception as exc:  # the Dask worker itself was lost
                    yield error_row(futures[fut], f"Dask task failed: {type(exc).__name__}: {exc}")
        finally:
            if own:
                client.close()

    def __repr__(self) -> str:
        return f"DaskExecutor({self.cluster!r})"


def make_executor(executor: Any = None, workers: int | None = None):
    """An executor from ``compare``'s ``executor`` argument.

    ``None`` or ``"local"`` → :class:`LocalExecutor` (``workers`` processes, default every core);
    ``"inline"`` → :class:`InlineExecutor`; a ``"tcp://..."`` / ``"tls://..."`` address, a
    ``distributed.Client`` or a cluster object → :class:`DaskExecutor`; an object with a ``map``
    method is used as it is.

    Examples
    --------
    >>> make_executor("inline"), make_executor(None, workers=2), make_executor("tcp://scheduler:8786")
    (InlineExecutor(), LocalExecutor(workers=2), DaskExecutor('tcp://scheduler:8786'))
    """
    if executor is None or executor == "local":
        return LocalExecutor(workers)
    if executor == "inline":
        return InlineExecutor()
    if isinstance(executor, str):
        if "://" in executor or ":" in executor:
            return DaskExecutor(executor)
        raise ValueError(f"executor = {executor!r}: use None, 'local', 'inline' or a Dask scheduler address")
    if hasattr(executor, "map") and hasattr(executor, "workers") and not _is_dask(executor):
        return executor
    if _is_dask(executor):
        return DaskExecutor(executor)
    raise TypeError(f"executor must be None, 'local', 'inline', a Dask address, client or cluster; "
                    f"got {type(executor).__name__}")


def _is_dask(obj: Any) -> bool:
    mod = type(obj).__module__ or ""
    return mod.startswith("distributed") or hasattr(obj, "scheduler_address")
