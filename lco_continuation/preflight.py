"""Checks of a run's arguments made before the first stage, so that a run that cannot
finish is refused (exit status 2) before any work: the run folder can be written and
the run files already in it are readable, and the scheduler address is well formed,
answers within a timeout and has a worker."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

#: seconds to wait for a ``--scheduler`` to answer and to have a worker
SCHEDULER_TIMEOUT = 10.0

#: files of a run folder that a rerun reads back (pipeline.run_case)
RUN_FILES = ("results.json", ".stages.json")


class RunArgumentError(ValueError):
    """A run argument (``--out``, ``--scheduler``) that cannot work; the message names it."""


def scheduler_timeout() -> float:
    """Seconds to wait for a scheduler: ``LCO_SCHEDULER_TIMEOUT`` or
    :data:`SCHEDULER_TIMEOUT`."""
    text = os.environ.get("LCO_SCHEDULER_TIMEOUT", "")
    try:
        value = float(text) if text else SCHEDULER_TIMEOUT
    except ValueError:
        value = -1.0
    if not 0 < value < float("inf"):
        raise RunArgumentError(f"LCO_SCHEDULER_TIMEOUT: expected a positive number of "
                               f"seconds (got {text!r})")
    return value


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_out_dir(path) -> None:
    """``--out`` is a directory, or can be made one, that this process can write in (a
    probe file is created and removed in the nearest existing directory)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise RunArgumentError(f"--out: {p} exists and is not a directory")
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise RunArgumentError(f"--out: {base} is not a directory, so {p} cannot be made")
    try:
        fd, probe = tempfile.mkstemp(prefix=".lco-write-probe.", suffix=".tmp", dir=base)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise RunArgumentError(f"--out: cannot write in {base} ({e.strerror or e}); "
                               f"choose another output directory") from None


def _run_file_problem(f: Path):
    """Why the run file ``f`` cannot be read back, or None."""
    try:
        data = json.loads(f.read_bytes().decode("utf-8"))
    except OSError as e:
        return e.strerror or str(e)
    except UnicodeDecodeError:
        return "not UTF-8 text"
    except ValueError as e:
        return f"not valid JSON: {e}"
    if not isinstance(data, dict):
        return f"expected a JSON object, found a {type(data).__name__}"
    if f.name == ".stages.json" and not all(isinstance(v, str) for v in data.values()):
        return "expected stage names mapped to hashes"
    return None


def check_run_files(path) -> None:
    """Run files already in ``--out`` are readable; a corrupt one is refused, named, and
    left as it is (moving it away makes the run recompute the stages it recorded)."""
    for name in RUN_FILES:
        f = Path(path) / name
        if not f.exists():
            continue
        problem = _run_file_problem(f)
        if problem:
            raise RunArgumentError(
                f"--out: {f} cannot be read back ({problem}); move it away or delete it "
                f"to recompute the stages it recorded, or choose another output directory")


def parse_scheduler(address: str) -> str:
    """The address in full (``tcp://`` when no scheme is given); raise
    :class:`RunArgumentError` for an unknown scheme, a missing host or port, or a port
    out of range."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port, unparse_address
    from distributed.comm.registry import get_backend
    try:
        scheme, loc = parse_address(address)
        get_backend(scheme)
        if scheme == "inproc":
            raise ValueError("inproc addresses are for a scheduler in this process only")
        host, port = parse_host_port(loc)
    except ValueError as e:
        raise RunArgumentError(f"--scheduler: {address!r} is not a scheduler address ({e}); "
                               "expected e.g. tcp://127.0.0.1:8786") from None
    if not host:
        raise RunArgumentError(f"--scheduler: {address!r} has no host; expected e.g. "
                               "tcp://127.0.0.1:8786")
    if not 0 < int(port) < 65536:
        raise RunArgumentError(f"--scheduler: port {port} of {address!r} is not in 1-65535")
    return unparse_address(scheme, loc)


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT) -> str:
    """Connect to the scheduler at ``address`` and wait for a worker, each within
    ``timeout`` s; return the parsed address or raise :class:`RunArgumentError`."""
    full = parse_scheduler(address)
    from distributed import Client
    try:
        client = Client(full, timeout=timeout)
    except (OSError, TimeoutError) as e:
        raise RunArgumentError(f"--scheduler: no scheduler answered at {full} within "
                               f"{timeout:g} s ({type(e).__name__}: {e})") from None
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise RunArgumentError(f"--scheduler: the scheduler at {full} has no worker (waited "
                               f"{timeout:g} s); start a worker or use --workers N") from None
    finally:
        client.close()
    return full
