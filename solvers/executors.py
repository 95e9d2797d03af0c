"""Where the runs of a comparison happen: in this process, in isolated local worker processes, or on a
Dask cluster — the same task, the same row, whichever executor runs it.

A *task* is a plain dict (instance name, method, seed, time limit, options, the pickled problem); a
*row* is the plain dict :func:`run_task` returns (status, objective, bound, seconds, peak memory,
versions, message).  Every executor maps tasks to rows and yields each row as soon as it is ready.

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

Examples
--------
>>> import pickle
>>> from solvers import LinearProgram
>>> lp = LinearProgram(c=[1.0], A=[[1.0]], row_lower=[2.0], row_upper=[3.0])
>>> task = make_task("k", "tiny", pickle.dumps(lp), "highs")
>>> row = run_task(task)
>>> row["status"], row["objective"]
('OPTIMAL', 2.0)
"""

from __future__ import annotations

import os
import pickle
import queue
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from datetime import datetime, timezone
from functools import lru_cache
from typing import Any, Iterable, Iterator

__all__ = ["SKIPPED", "make_task", "run_task", "WorkerProcess", "InlineExecutor", "LocalExecutor", "DaskExecutor",
           "make_executor", "package_versions", "machine_info", "DEFAULT_GRACE"]

#: seconds a run may exceed its time limit before its worker is killed (plus 10 % of the limit)
DEFAULT_GRACE = 5.0

#: status of a stored row whose method refused the instance (e.g. a single-salesman back-end given an
#: mTSP): kept in the store so a resumed run skips it, left out of tables like a method that does not apply
SKIPPED = "SKIPPED"

#: seconds a fresh worker may take to import its packages and unpickle a problem
STARTUP_TIMEOUT = 120.0

_HEADER = struct.Struct("!Q")


# ----------------------------------------------------------------------------------------------
# tasks and rows
# ----------------------------------------------------------------------------------------------
def make_task(key: str, instance: str, problem: bytes, method: str, *, seed: int | None = None,
              time_limit: float | None = None, options: dict | None = None, known_optimum: float | None = None,
              sense: str = "min", method_kind: str = "", memory_limit_mb: float | None = None,
              grace: float | None = None) -> dict:
    """A task: everything a worker needs to run ``method`` on the pickled ``problem``, as a plain dict."""
    return {"key": key, "instance": instance, "problem": problem, "method": method, "seed": seed,
            "time_limit": time_limit, "options": dict(options or {}), "known_optimum": known_optimum,
            "sense": sense, "method_kind": method_kind, "memory_limit_mb": memory_limit_mb,
            "grace": DEFAULT_GRACE if grace is None else float(grace)}


def _base_row(task: dict) -> dict:
    return {"key": task["key"], "instance": task["instance"], "method": task["method"], "seed": task["seed"],
            "known_optimum": task["known_optimum"], "sense": task["sense"], "method_kind": task["method_kind"],
            "time_limit": task["time_limit"], "options": task["options"],
            "versions": package_versions(task.get("method_name") or task["method"]),
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def error_row(task: dict, message: str, seconds: float | None = None, worker: str | None = None) -> dict:
    """The ``ERROR`` row of a task that produced no answer (killed, crashed, unpicklable...)."""
    row = _base_row(task)
    row.update(status="ERROR", message=message, seconds=seconds, finished_at=_now())
    if worker:
        row["worker"] = worker
    return row


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def _peak_rss_reset() -> None:
    try:  # Linux: writing 5 to clear_refs resets the peak resident set size (VmHWM)
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


def _peak_rss_mb() -> float | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    try:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    except Exception:  # pragma: no cover - non-POSIX
        return None


def _verify_form(form, solution) -> tuple[bool, str]:
    """Independent check of a raw form solution (a form has no model ``verify()``)."""
    import numpy as np

    from .forms import FlowNetwork, LinearProgram
    from .tour import TourProblem

    if isinstance(form, (LinearProgram, FlowNetwork)):
        x = np.asarray(solution, dtype=float)
        scale = 1.0 + float(np.abs(x).max(initial=0.0))
        res = form.residual(x)
        if res > 1e-6 * scale:
            return False, f"largest constraint violation {res:.3g} exceeds tolerance {1e-6 * scale:.3g}"
        return True, ""
    if isinstance(form, TourProblem) and form.salesmen == 1 and form.clusters is None:
        order = np.asarray(solution, dtype=np.int64).ravel()
        if sorted(order.tolist()) != list(range(form.n)):
            return False, f"tour is not a permutation of the {form.n} nodes"
        if form.start is not None and order[0] != form.start:
            return False, f"tour starts at {order[0]}, not at start = {form.start}"
        if form.end is not None and not form.closed and order[-1] != form.end:
            return False, f"path ends at {order[-1]}, not at end = {form.end}"
        return True, ""
    return True, "(form solution checked by objective only)"


def run_task(task: dict, problem: Any = None) -> dict:
    """Run one task in this process and return its row (statuses and failures become row fields).

    A model's answer goes through its ``verify()`` (inside :func:`solvers.solve`); a form's answer is
    checked against its constraints here.  An answer that fails the check becomes an ``ERROR`` row
    with the violation, never a kept result.  ``problem`` is the task's problem when already unpickled.
    """
    from .errors import UnsupportedForm, VerificationError
    from .forms import Form, objective_of
    from .model import Model
    from .solving import solve

    row = _base_row(task)
    t0 = time.perf_counter()
    limit = _set_memory_limit(task.get("memory_limit_mb"))
    _peak_rss_reset()
    try:
        if problem is None:
            problem = pickle.loads(task["problem"])
        row["problem_type"] = type(problem).__name__
        res = solve(problem, task.get("method_name") or task["method"], time_limit=task["time_limit"],
                    seed=task["seed"], **task["options"])
        row.update(status=res.status.name, objective=res.objective, bound=res.bound, gap=res.gap,
                   message=res.message or "")
        verify_s = res.timings.get("verify")
        if isinstance(problem, Form) and res.status.has_solution:
            tv = time.perf_counter()
            ok, why = _verify_form(problem, res.solution)
            verify_s = time.perf_counter() - tv
            if not ok:
                row.update(status="ERROR", message=f"answer fails the check of the form: {why}")
            else:
                row["objective"] = objective_of(problem, res.solution)
                if why:
                    row["message"] = (row["message"] + " " + why).strip()
        if (isinstance(problem, Model) and res.status.name == "INFEASIBLE" and res.certificate is not None
                and type(problem).verify_certificate is not Model.verify_certificate):
            cert = problem.verify_certificate(res.certificate)
            if not cert.feasible:
                row.update(status="ERROR", message="infeasibility certificate rejected: "
                           + "; ".join(cert.violations[:3]))
        row.update(compile_seconds=res.timings.get("compile"), solve_seconds=res.timings.get("solve"),
                   verify_seconds=verify_s)
    except UnsupportedForm as exc:  # the back-end refuses this instance of its form: not a failure
        row.update(status=SKIPPED, message=f"does not apply: {exc}")
    except VerificationError as exc:
        row.update(status="ERROR", message=f"verify() rejected the answer: {exc}")
    except MemoryError:
        row.update(status="ERROR", message=f"out of memory (memory limit {task.get('memory_limit_mb')} MB)")
    except Exception as exc:  # misuse (unsupported form, missing back-end) is this run's error
        row.update(status="ERROR", message=f"{type(exc).__name__}: {exc}")
    finally:
        _restore_memory_limit(limit)
    row["seconds"] = time.perf_counter() - t0
    row["peak_memory_mb"] = _peak_rss_mb()
    row["finished_at"] = _now()
    for k in ("objective", "bound", "gap"):
        if row.get(k) is not None:
            row[k] = float(row[k])
    return row


def _set_memory_limit(limit_mb):
    if not limit_mb:
        return None
    try:
        import resource
    except ImportError:  # pragma: no cover - non-POSIX
        return None
    old = resource.getrlimit(resource.RLIMIT_AS)
    used = 0
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    used = int(line.split()[1]) * 1024
    except OSError:
        pass
    soft = used + int(limit_mb * 2**20)
    if old[1] != resource.RLIM_INFINITY:
        soft = min(soft, old[1])
    resource.setrlimit(resource.RLIMIT_AS, (soft, old[1]))
    return old


def _restore_memory_limit(old) -> None:
    if old is not None:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, old)


# ----------------------------------------------------------------------------------------------
# versions and machine
# ----------------------------------------------------------------------------------------------
_DIST = {"highs": "highspy", "cvxpy": "cvxpy", "pyomo": "pyomo", "networkx": "networkx", "ortools": "ortools",
         "lkh": "elkai", "qpsolvers": "qpsolvers", "scip": "pyscipopt"}


@lru_cache(maxsize=None)
def package_versions(method: str = "") -> dict[str, str]:
    """Versions of Python, navopt, numpy, scipy and the packages the method's back-end needs."""
    from importlib import metadata

    from .registry import all_backends, split_method

    names = ["navopt", "numpy", "scipy"]
    base, inner = split_method(method)
    for b in all_backends():
        if b.name == base:
            names += list(b.requires)
    if base in _DIST:
        names.append(_DIST[base])
    if inner:
        names.append(inner.lower())
    out = {"python": sys.version.split()[0]}
    for n in dict.fromkeys(names):
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            continue
    return out


def machine_info() -> dict[str, Any]:
    """The machine a sweep runs on: host, OS, CPU, cores, memory, Python and core package versions."""
    import platform

    info = {"host": socket.gethostname(), "platform": platform.platform(), "python": sys.version.split()[0],
            "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
        with open("/proc/meminfo") as f:
            info["memory_gb"] = round(int(f.readline().split()[1]) / 2**20, 1)
    except OSError:
        pass
    from importlib import metadata

    for n in ("navopt", "numpy", "scipy", "pandas", "highspy", "cvxpy", "ortools", "pyscipopt", "networkx",
              "pyomo", "elkai", "dask", "distributed"):
        try:
            info[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            pass
    return info


# ----------------------------------------------------------------------------------------------
# the isolated worker process
# ----------------------------------------------------------------------------------------------
def _worker_main() -> None:  # pragma: no cover - runs in the child interpreter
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
    import solvers  # noqa: F401  (warm the imports once)

    while True:
        head = proto_in.read(_HEADER.size)
        if len(head) < _HEADER.size:
            return
        (n,) = _HEADER.unpack(head)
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

    from .registry import all_backends, split_method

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
    out.write(_HEADER.pack(len(data)) + data)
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
            [sys.executable, "-c", "from solvers.executors import _worker_main; _worker_main()"],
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
        (n,) = _HEADER.unpack(self._read(_HEADER.size, deadline))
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
                self._proc.stdin.write(_HEADER.pack(len(data)) + data)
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
    (['OPTIMAL', 'OPTIMAL'], True)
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
