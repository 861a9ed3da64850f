"""``lco run``'s arguments are checked before the first stage: an output folder that
cannot be written or whose run files cannot be read back, and a scheduler address that
is malformed, does not answer or has no worker, exit with status 2, a message naming
the argument or file, no traceback, and nothing written."""
import errno
import socket
import time
from pathlib import Path

import pytest

from lco_continuation.cli import main

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"


def _snapshot(d: Path) -> dict:
    return {p.relative_to(d): (p.read_bytes() if p.is_file() else None)
            for p in sorted(d.rglob("*"))} if d.exists() else {}


def _refused(capsys, args, must_contain, out: Path):
    before = _snapshot(out)
    rc = main(["run", str(CASE), "--out", str(out), "--quiet", *args])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert must_contain in err, err
    assert "Traceback" not in err
    assert _snapshot(out) == before, "a refused run must write nothing"
    return err


def test_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "out"
    f.write_text("x")
    _refused(capsys, [], f"--out: {f} exists and is not a directory", f)


def test_out_below_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    _refused(capsys, [], f"--out: {f} is not a directory, so {f / 'out'} cannot be made",
             f / "out")


def test_out_on_a_read_only_file_system(tmp_path, capsys, monkeypatch):
    """The write probe fails as on a read-only mount (EROFS)."""
    import lco_continuation.preflight as preflight

    def read_only(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")
    monkeypatch.setattr(preflight.tempfile, "mkstemp", read_only)
    out = tmp_path / "ro" / "out"
    _refused(capsys, [], f"--out: cannot write in {tmp_path} (Read-only file system)", out)
    assert not (tmp_path / "ro").exists()


@pytest.mark.parametrize("name, content, problem", [
    ("results.json", b"\xff\xfe\x00{", "not UTF-8 text"),
    ("results.json", b'{"case": "x", "modes": ', "not valid JSON"),
    ("results.json", b"[1, 2]", "expected a JSON object, found a list"),
    (".stages.json", b"[]", "expected a JSON object, found a list"),
    (".stages.json", b'{"modes": 3}', "expected stage names mapped to hashes"),
    (".stages.json", b"\x00\x01binary", "not valid JSON"),
])
def test_corrupt_run_file_is_named(tmp_path, capsys, name, content, problem):
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_bytes(content)
    _refused(capsys, [], f"--out: {out / name} cannot be read back ({problem}", out)


def test_run_file_that_is_a_directory(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "results.json").mkdir(parents=True)
    _refused(capsys, [], f"--out: {out / 'results.json'} cannot be read back (Is a directory)", out)


@pytest.mark.parametrize("address, must_contain", [
    ("bogus://127.0.0.1:8786", "unknown address scheme 'bogus'"),
    ("tcp://127.0.0.1", "missing port number"),
    ("127.0.0.1", "missing port number"),
    ("tcp://127.0.0.1:99999", "port 99999 of 'tcp://127.0.0.1:99999' is not in 1-65535"),
    ("tcp://:8786", "has no host"),
    ("inproc://x", "inproc addresses are for a scheduler in this process only"),
    ("tcp://127.0.0.1:port", "is not a scheduler address"),
])
def test_malformed_scheduler_address(tmp_path, capsys, address, must_contain):
    t0 = time.perf_counter()
    err = _refused(capsys, ["--scheduler", address], must_contain, tmp_path / "out")
    assert err.startswith("lco: bad input: --scheduler:")
    assert time.perf_counter() - t0 < 2.0


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_no_scheduler_at_the_address(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("LCO_SCHEDULER_TIMEOUT", "1")
    port = _closed_port()
    t0 = time.perf_counter()
    _refused(capsys, ["--scheduler", f"127.0.0.1:{port}"],
             f"--scheduler: no scheduler answered at tcp://127.0.0.1:{port} within 1 s",
             tmp_path / "out")
    assert time.perf_counter() - t0 < 10.0


def test_scheduler_without_workers(tmp_path, capsys, monkeypatch):
    from distributed import LocalCluster
    monkeypatch.setenv("LCO_SCHEDULER_TIMEOUT", "1")
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster:
        t0 = time.perf_counter()
        _refused(capsys, ["--scheduler", cluster.scheduler_address],
                 f"--scheduler: the scheduler at {cluster.scheduler_address} has no worker "
                 "(waited 1 s)", tmp_path / "out")
        assert time.perf_counter() - t0 < 10.0


@pytest.mark.parametrize("value", ["abc", "0", "-3", "inf"])
def test_bad_scheduler_timeout(tmp_path, capsys, monkeypatch, value):
    monkeypatch.setenv("LCO_SCHEDULER_TIMEOUT", value)
    _refused(capsys, ["--scheduler", "tcp://127.0.0.1:8786"],
             f"LCO_SCHEDULER_TIMEOUT: expected a positive number of seconds (got '{value}')",
             tmp_path / "out")


def test_api_runs_the_same_checks(tmp_path):
    from lco_continuation import api
    from lco_continuation.preflight import RunArgumentError
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text("{")
    with pytest.raises(RunArgumentError, match="results.json cannot be read back"):
        api.run(CASE, out)
    assert [p.name for p in out.iterdir()] == ["results.json"]
