"""Progress and log lines of a run (lco_continuation.progress.Console): on a terminal,
log lines are whole lines between bar redraws; elsewhere only whole lines are written,
progress included; --quiet writes nothing. The ``lco`` command piped to a file writes
complete lines and ends with the report's path."""
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from lco_continuation.progress import Console

ROOT = Path(__file__).resolve().parents[2]


def test_piped_output_is_whole_lines_with_progress():
    out = io.StringIO()
    c = Console(stream=out, interval=0.0, tty=False)
    for i in c.bar(range(3), total=3, desc="map"):
        c.log(f"[map] row {i}")
    text = out.getvalue()
    assert "\r" not in text
    assert text.splitlines() == ["[map] row 0", "[map] 1/3, 0 s", "[map] row 1", "[map] 2/3, 0 s",
                                 "[map] row 2", "[map] 3/3, 0 s"]


def test_activity_says_it_is_working_when_nothing_else_is_printed():
    out = io.StringIO()
    c = Console(stream=out, interval=0.5, tty=False)
    with c.activity("rfa") as note:
        note("IPOPT on the lag roots")
        time.sleep(2.3)
    lines = out.getvalue().splitlines()
    assert lines and all(ln.startswith("[rfa] working (IPOPT on the lag roots), ") for ln in lines)


def test_terminal_log_lines_are_not_inside_bars():
    out = io.StringIO()
    c = Console(stream=out, tty=True)
    with c.activity("branches"):
        for i in c.bar(range(4), total=4, desc="simulate"):
            c.log(f"[simulate] U = {i} m/s")
            time.sleep(0.05)
    # each log line, after the bars are cleared (the last carriage return; cursor moves
    # removed), is the message alone
    text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", out.getvalue())
    seen = [ln.rsplit("\r", 1)[-1] for ln in text.split("\n") if "U = " in ln]
    assert seen == [f"[simulate] U = {i} m/s" for i in range(4)]


def test_quiet_writes_nothing():
    out = io.StringIO()
    c = Console(quiet=True, stream=out, interval=0.0, tty=True)
    with c.activity("rfa"):
        for _ in c.bar(range(3), total=3, desc="x"):
            c.log("[x] line")
    assert out.getvalue() == ""


def _lco(*args, cwd=None):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "lco_continuation", *args], env=env, cwd=cwd,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)


def test_piped_run_writes_whole_lines_and_ends_with_the_report(tmp_path):
    case = ROOT / "cases" / "conner1997_typical_section.yaml"
    p = _lco("run", str(case), "--out", str(tmp_path / "run"), "--only", "flutter")
    assert p.returncode == 0, p.stderr
    assert "\r" not in p.stderr
    assert all(ln.startswith("[") for ln in p.stderr.splitlines()), p.stderr
    assert "[flutter] done in" in p.stderr
    last = p.stdout.splitlines()[-1]
    assert last.startswith("report: none in ")        # --only flutter writes no report
    assert p.stdout.splitlines()[0].startswith("linear flutter (K_theta = 2.025 N m/rad): ")
    p = _lco("run", str(case), "--out", str(tmp_path / "run"), "--only", "report", "--quiet")
    assert p.returncode == 0 and p.stderr == ""
    report = (tmp_path / "run" / "report.html").resolve()
    assert p.stdout.splitlines()[-1] == f"report: {report}"
    assert report.exists()


def test_no_working_line_while_a_bar_counts():
    out = io.StringIO()
    c = Console(stream=out, interval=0.4, tty=False)
    with c.activity("map"):
        for _ in c.bar(range(3), total=3, desc="map"):
            time.sleep(0.6)
    lines = out.getvalue().splitlines()
    assert lines and not any("working" in ln for ln in lines), lines
