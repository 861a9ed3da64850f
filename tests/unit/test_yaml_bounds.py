"""The case-file reader is bounded: a YAML alias bomb ("billion laughs", 9^9 values under
a known key) is refused by ``lco check`` quickly and in little memory, measured on the
child process (its CPU time and peak resident memory from getrusage; the wall time is
bounded loosely, as the machine is shared); duplicate keys are refused with both lines;
values in messages are cut."""
import json
import subprocess
import sys
import time

import pytest

from lco_continuation.cases import CaseError
from lco_continuation.cases.errors import EXCERPT_CHARS, excerpt
from lco_continuation.cases.yaml_reader import read_yaml

CASE = """name: bomb
model: typical_section
hinge: {{stiffness: 2.0, freeplay_deg: 1.0}}
flight: {{mach: 0.0, density: 1.2, speeds: {{start: 2.0, stop: 20.0, step: 1.0}}}}
aero: {{method: theodorsen}}
map:
  speeds: {{start: 4.0, stop: 8.0, step: 2.0}}
  theta0_over_delta: {values}
"""


def _bomb(levels=9, width=9) -> str:
    items = ["&l0 [" + ", ".join(["1.0"] * width) + "]"]
    items += [f"&l{i} [" + ", ".join([f"*l{i - 1}"] * width) + "]" for i in range(1, levels)]
    return "[" + ", ".join(items) + "]"


#: runs a command and prints its exit status, stderr, wall and CPU time and peak resident
#: memory as JSON. A small process of its own: a child's peak memory (ru_maxrss) counts
#: the pages of the process it was forked from, so measuring from the test process
#: would add pytest's own memory.
LAUNCHER = """
import json, os, subprocess, sys, time
t0 = time.perf_counter()
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
err = p.stderr.read().decode()
_, status, usage = os.wait4(p.pid, 0)
print(json.dumps({"rc": os.waitstatus_to_exitcode(status), "err": err,
                  "wall": time.perf_counter() - t0, "cpu": usage.ru_utime + usage.ru_stime,
                  "rss_mb": usage.ru_maxrss / 1024.0}))
"""


def _run_measured(args):
    """(exit status, stderr, wall time s, CPU time s, peak resident memory MB) of a
    child process, from os.wait4's resource usage (ru_maxrss: KiB on Linux)."""
    out = subprocess.run([sys.executable, "-S", "-c", LAUNCHER, *args], capture_output=True,
                         text=True, check=True).stdout
    m = json.loads(out)
    return m["rc"], m["err"], m["wall"], m["cpu"], m["rss_mb"]


def test_alias_bomb_is_refused_fast_and_small(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(CASE.format(values=_bomb()))
    rc, err, wall, cpu, rss_mb = _run_measured([sys.executable, "-m", "lco_continuation",
                                                "check", str(path)])
    assert rc == 2, err
    assert "map.theta0_over_delta" in err and "more than 100000 values" in err, err
    assert "Traceback" not in err and len(err) < 500
    assert cpu < 2.0, f"{cpu:.2f} s of CPU"
    assert rss_mb < 200.0, f"{rss_mb:.0f} MB"
    assert wall < 10.0, f"{wall:.2f} s"


def test_the_same_case_without_the_bomb_is_valid(tmp_path):
    """The bomb test's case is refused for its bomb alone."""
    path = tmp_path / "case.yaml"
    path.write_text(CASE.format(values="[1.0, 2.0]"))
    rc, err, _, _, _ = _run_measured([sys.executable, "-m", "lco_continuation", "check", str(path)])
    assert rc == 0, err


def test_duplicate_key_names_path_and_lines():
    text = "hinge:\n  stiffness: 1.0\n  freeplay_deg: 0.1\n  freeplay_deg: 0.2\n"
    with pytest.raises(CaseError, match=r"c.yaml: hinge.freeplay_deg: duplicate key at line 4 "
                                        r"\(first at line 3\)"):
        read_yaml(text, "c.yaml")


def test_same_key_in_different_mappings_is_fine():
    data = read_yaml("a: {start: 1, stop: 2}\nb: {start: 3, stop: 4}\n", "c.yaml")
    assert data == {"a": {"start": 1, "stop": 2}, "b": {"start": 3, "stop": 4}}


def test_merge_keys_are_not_duplicates():
    data = read_yaml("base: &b {start: 1, stop: 2}\nr: {<<: *b, stop: 5}\n", "c.yaml")
    assert data["r"] == {"start": 1, "stop": 5}


def test_shared_aliases_within_the_bound_are_read():
    data = read_yaml("a: &a [1, 2, 3]\nb: [*a, *a]\n", "c.yaml")
    assert data["b"] == [[1, 2, 3], [1, 2, 3]]


def test_excerpt_of_a_huge_nested_value_is_short():
    inner = [1.0] * 9
    for _ in range(8):
        inner = [inner] * 9          # 9^9 numbers by reference: repr() would never end
    t0 = time.perf_counter()
    text = excerpt(inner)
    assert time.perf_counter() - t0 < 0.1
    assert len(text) <= EXCERPT_CHARS and text.startswith("[[")


def test_the_measurement_is_the_childs_own():
    """A child that holds 300 MB and spins for 0.5 s of CPU is measured as such, and a
    small child stays small however large the test process is (the bomb test's bounds
    are real measurements of lco check alone)."""
    rc, err, _, cpu, rss_mb = _run_measured(
        [sys.executable, "-c", "import time\nb = bytearray(300 * 2**20)\nb[::4096] = b'x' * len(b[::4096])\n"
         "t = time.process_time()\nwhile time.process_time() - t < 0.5: pass"])
    assert rc == 0, err
    assert rss_mb > 290 and cpu > 0.5
    ballast = bytearray(400 * 2**20)
    ballast[::4096] = b"x" * len(ballast[::4096])
    rc, err, _, _, rss_mb = _run_measured([sys.executable, "-c", "pass"])
    assert rc == 0 and rss_mb < 50, rss_mb
    del ballast


def test_a_bomb_used_as_a_key_is_not_formatted():
    """A list key made of aliases is refused by its line, never expanded."""
    text = CASE.format(values="[1.0]") + f"? {_bomb(levels=5)}\n: 1\n"
    t0 = time.perf_counter()
    with pytest.raises(CaseError, match=r"c.yaml: broken YAML at line 9, column 3: found unhashable key"):
        read_yaml(text, "c.yaml")
    assert time.perf_counter() - t0 < 1.0


def test_a_long_unknown_key_is_cut_in_the_message(tmp_path, capsys):
    from lco_continuation.cli import main
    path = tmp_path / "case.yaml"
    path.write_text(CASE.format(values="[1.0]") + "k" * 1000 + ": 1\n")   # YAML: keys < 1024
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "kkk...: unknown key" in err and len(err) < 300
