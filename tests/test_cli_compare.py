"""``navopt compare`` / ``navopt report``: a suite, a store that resumes, exports, and an HTML report that
opens in headless Chromium without console errors and shows its profile images."""

from __future__ import annotations

import asyncio
import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pandas as pd
import pytest

from formulations.app.cli import main
from solvers.compare.store import ResultStore


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    store = d / "results.sqlite"
    assert main(["compare", "--suite", "forms", "--quick", "--methods", "highs", "--store", str(store),
                 "--executor", "inline", "--no-progress"]) == 0
    with ResultStore(store) as st:
        first = st.rows()
    assert main(["compare", "--suite", "forms", "--quick", "--methods", "highs", "ssp", "--time-limit", "20",
                 "--store", str(store), "--workers", "2", "--no-progress", "--report", str(d / "report.html"),
                 "--csv", str(d / "rows.csv")]) == 0
    return d, store, first


def test_compare_resumes_from_the_store_and_reports(compared, capsys):
    d, store, first = compared
    with ResultStore(store) as st:
        rows = st.rows()
    # the second call added the ssp rows and the highs rows under its own time limit, kept the first ones
    assert set(first.key) <= set(rows.key) and rows.key.is_unique
    assert set(rows.method) == {"highs", "ssp"} and set(rows.status) == {"optimal"}
    kept = rows[rows.key.isin(first.key)].reset_index(drop=True)
    pd.testing.assert_frame_equal(kept, first)
    csv = pd.read_csv(d / "rows.csv")
    assert len(csv) == len(rows)
    text = (d / "report.html").read_text()
    assert "Performance profile: time" in text and "Machine and versions" in text and "scp" not in text
    assert main(["report", str(store), "--out", str(d / "again.html")]) == 0
    assert "Performance profile: solution quality" in (d / "again.html").read_text()
    assert "report" in capsys.readouterr().out


def test_cli_errors_are_reported_not_raised(tmp_path, capsys):
    assert main(["compare", "--suite", "no-such-suite", "--methods", "highs"]) == 2
    assert "no-such-suite" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "missing.sqlite")]) == 2
    assert main(["compare", "--list-suites"]) == 0
    assert "forms" in capsys.readouterr().out


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed (Debian: apt-get install chromium)")
def test_report_opens_in_headless_chromium_without_console_errors(compared):
    pytest.importorskip("tornado", reason="the DevTools client uses tornado's websocket")
    d, _, _ = compared
    console, page = open_in_chromium(d / "report.html")
    assert console == []
    images = page["images"]
    ids = {img["id"] for img in images}
    assert {"profile-time", "profile-quality", "gap-bars"} <= ids
    assert all(img["complete"] and img["width"] >= 800 and img["height"] > 100 for img in images)
    assert all(img["shown"] >= 800 for img in images)  # drawn at >= 800 px in a 1280 px window


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed (Debian: apt-get install chromium)")
def test_report_is_sorted_has_one_header_row_and_wraps_messages(tmp_path):
    """Issue 14, item 9: "All runs" sorted by instance then method; one header row in the summary;
    messages left-aligned and wrapping inside their column; figures >= 800 px wide."""
    pytest.importorskip("tornado", reason="the DevTools client uses tornado's websocket")
    from solvers.compare.report import write_report

    long = "a long message from the solver " * 12
    df = pd.DataFrame({"instance": ["b", "a", "b", "a"], "method": ["y", "y", "x", "x"], "seed": [0] * 4,
                       "status": ["feasible", "optimal", "optimal", "optimal"], "objective": [6.0, 5.0, 5.0, 5.0],
                       "bound": [None, 5.0, 5.0, 5.0], "seconds": [1.0, 1.0, 0.5, 1.0],
                       "message": [long, "ok", "ok", "ok"], "method_kind": ["heuristic", "exact", "exact", "exact"]})
    path = write_report(df, tmp_path / "r.html")
    console, page = open_in_chromium(path)
    assert console == []
    assert page["runs"] == [["a", "x"], ["a", "y"], ["b", "x"], ["b", "y"]]
    assert page["summary_header_rows"] == 1
    message = page["message"]
    assert message["align"] in ("left", "start") and message["lines"] > 1 and message["width"] < 700
    assert all(img["width"] >= 800 and img["shown"] >= 800 for img in page["images"])


# --- a minimal Chrome DevTools Protocol client (tornado's websocket; no webdriver needed) -------------
def open_in_chromium(html_path: Path, timeout: float = 60.0):
    """Load a page in headless Chromium; return (console errors and warnings, [image states])."""
    profile = tempfile.mkdtemp()
    proc = subprocess.Popen([_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                             "--no-first-run", "--remote-debugging-port=0", f"--user-data-dir={profile}",
                             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        port_file = Path(profile) / "DevToolsActivePort"
        end = time.monotonic() + timeout
        while not (port_file.exists() and port_file.read_text().strip()):
            if time.monotonic() > end or proc.poll() is not None:
                raise RuntimeError("chromium did not start its DevTools endpoint")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        return asyncio.run(_drive(port, Path(html_path).resolve().as_uri(), timeout))
    finally:
        proc.kill()
        proc.wait()
        shutil.rmtree(profile, ignore_errors=True)


async def _drive(port: int, url: str, timeout: float):
    from tornado.httpclient import AsyncHTTPClient
    from tornado.websocket import websocket_connect

    listing = await AsyncHTTPClient().fetch(f"http://127.0.0.1:{port}/json/list")
    page = next(t for t in json.loads(listing.body) if t["type"] == "page")
    ws = await websocket_connect(page["webSocketDebuggerUrl"], max_message_size=2**28)
    console: list[str] = []
    state = {"next": 0, "loaded": False}

    def collect(msg):
        m, p = msg.get("method"), msg.get("params", {})
        if m == "Runtime.consoleAPICalled" and p["type"] in ("error", "assert", "warning"):
            console.append(" ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
        elif m == "Runtime.exceptionThrown":
            console.append(p["exceptionDetails"].get("text", "exception"))
        elif m == "Log.entryAdded" and p["entry"]["level"] in ("error", "warning"):
            console.append(p["entry"]["text"])
        elif m == "Page.loadEventFired":
            state["loaded"] = True

    async def call(method, **params):
        state["next"] += 1
        i = state["next"]
        await ws.write_message(json.dumps({"id": i, "method": method, "params": params}))
        while True:
            msg = json.loads(await asyncio.wait_for(ws.read_message(), timeout))
            if msg.get("id") == i:
                return msg.get("result", {})
            collect(msg)

    for domain in ("Runtime", "Log", "Page"):
        await call(f"{domain}.enable")
    await call("Page.navigate", url=url)
    end = time.monotonic() + timeout
    while not state["loaded"] and time.monotonic() < end:
        collect(json.loads(await asyncio.wait_for(ws.read_message(), timeout)))
    await call("Emulation.setDeviceMetricsOverride", width=1280, height=900, deviceScaleFactor=1, mobile=False)
    res = await call("Runtime.evaluate", returnByValue=True, expression=_PAGE_STATE)
    ws.close()
    return console, json.loads(res["result"]["value"])


#: what the tests read from the rendered page: images (natural and shown width), the (instance, method)
#: order of "All runs", the header rows of the summary table, and the layout of the longest message cell
_PAGE_STATE = """JSON.stringify((() => {
  const tables = Array.from(document.querySelectorAll('table'));
  const h2 = Array.from(document.querySelectorAll('h2'));
  const after = (title) => { const h = h2.find(e => e.textContent === title); let n = h && h.nextElementSibling;
    while (n && n.tagName !== 'TABLE') n = n.nextElementSibling; return n; };
  const runs = after('All runs'), summary = after('Summary per method');
  const cells = runs ? Array.from(runs.querySelectorAll('td.message')) : [];
  const longest = cells.sort((a, b) => b.textContent.length - a.textContent.length)[0];
  const lh = longest ? parseFloat(getComputedStyle(longest).lineHeight) || 16 : 16;
  return {
    images: Array.from(document.images).map(i => ({id: i.id, complete: i.complete, width: i.naturalWidth,
      height: i.naturalHeight, shown: i.getBoundingClientRect().width})),
    runs: runs ? Array.from(runs.querySelectorAll('tbody tr')).map(r => [r.cells[0].textContent,
      r.cells[1].textContent]) : [],
    summary_header_rows: summary ? summary.querySelectorAll('thead tr').length : 0,
    message: longest ? {align: getComputedStyle(longest).textAlign, width: longest.getBoundingClientRect().width,
      lines: Math.round(longest.getBoundingClientRect().height / lh)} : null,
  };
})())"""


def test_navopt_compare_killed_and_rerun_loses_and_repeats_nothing(tmp_path):
    """The issue's "done when": run ``navopt compare`` on a suite, kill it (SIGKILL), run it again."""
    import os
    import signal
    import sqlite3
    import sys

    pytest.importorskip("ortools", reason="the sweep uses OR-Tools routing, which runs to its time limit")
    root = Path(__file__).resolve().parents[1]
    store = tmp_path / "runs.sqlite"
    argv = [sys.executable, "-m", "formulations.app.cli", "compare", "--suite", "forms", "--quick", "--methods",
            "ortools", "--time-limit", "0.5", "--workers", "1", "--store", str(store), "--no-progress"]
    env = {**os.environ, "PYTHONPATH": str(root)}

    def stored() -> int:
        try:
            with sqlite3.connect(store, timeout=5) as db:
                return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        except sqlite3.OperationalError:
            return 0

    proc = subprocess.Popen(argv, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.monotonic() + 90
    while stored() < 5 and proc.poll() is None and time.monotonic() < end:  # 2 MILPs, 2 flows, then 2 tours
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with ResultStore(store) as st:
        before = st.rows()
    assert len(before) == 5, "the kill should land during the last tour (0.5 s)"
    done = subprocess.run(argv + ["--report", str(tmp_path / "report.html")], cwd=root, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with ResultStore(store) as st:
        after = st.rows()
        assert st.integrity_ok()
    assert len(after) == 6 and after.key.is_unique
    pd.testing.assert_frame_equal(after[after.key.isin(before.key)].reset_index(drop=True), before)
    assert "tour-1" in done.stdout and (tmp_path / "report.html").is_file()
