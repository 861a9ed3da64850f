"""The ``lco`` command (docs/contract.md)::

    lco run CASE.yaml --out DIR [--only STAGE[,STAGE...]] [--workers N]
            [--scheduler ADDRESS] [--quiet]
    lco check CASE.yaml
    lco export CASE.yaml --nastran DIR

Exit status: 0 done; 2 bad input (message names the key path, nothing written): a
case file that does not validate or exceeds its ``limits``, and run arguments that
cannot work (checked before the first stage: ``--out`` writable and its run files
readable, ``--scheduler`` reachable within ``LCO_SCHEDULER_TIMEOUT`` s, default 10, and
with a worker); 1 anything else, with a message. Log lines and progress go to stderr (none with
--quiet); a finished run ends with the headline answers and the report's path on stdout.
"""
from __future__ import annotations

import argparse
import os
import sys

from . import __version__


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        sys.stderr.write(f"lco: error: {message}\n")
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="lco", description="Flutter and LCO of wings with nonlinear control-surface hinges.")
    p.add_argument("--version", action="version", version=f"lco_continuation {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run the stages of a case")
    r.add_argument("case")
    r.add_argument("--out", required=True, help="output directory")
    r.add_argument("--only", help="comma-separated stages (and what they need)")
    r.add_argument("--workers", type=int, help="local worker processes for sweeps, maps and the LCO families (default: families on one per core)")
    r.add_argument("--scheduler", help="address of an existing dask.distributed scheduler")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    c = sub.add_parser("check", help="validate a case file")
    c.add_argument("case")
    e = sub.add_parser("export", help="write a plate-wing case as a NASTRAN SOL 145 deck")
    e.add_argument("case")
    e.add_argument("--nastran", required=True, metavar="DIR",
                   help="folder for <case name>.bdf (docs/nastran.md)")
    return p


def _bad_input(msg: str) -> int:
    sys.stderr.write(f"lco: bad input: {msg}\n")
    return 2


#: local worker processes at most per CPU (``--workers``)
WORKERS_PER_CPU = 4


def _run_arguments(args):
    """The checks of ``lco run``'s arguments made before any work: return
    (stages or None, an error message or None)."""
    from .pipeline import resolve
    from .preflight import (RunArgumentError, check_out_dir, check_run_files, check_scheduler,
                            scheduler_timeout)
    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    try:
        resolve(only)
    except ValueError as e:
        return None, f"--only: {e}"
    max_workers = WORKERS_PER_CPU * (os.cpu_count() or 1)
    if args.workers is not None and not 1 <= args.workers <= max_workers:
        return None, f"--workers: expected a whole number from 1 to {max_workers} (got {args.workers})"
    if args.workers is not None and args.scheduler:
        return None, "--workers and --scheduler: give one or the other"
    try:
        check_out_dir(args.out)
        check_run_files(args.out)
        if args.scheduler:
            args.scheduler = check_scheduler(args.scheduler, scheduler_timeout())
    except RunArgumentError as e:
        return None, str(e)
    return only, None


def _export(case, folder) -> int:
    """``lco export CASE --nastran DIR``: the SOL 145 deck and the modes' OP2
    (stages.export_nastran)."""
    from .cases import CaseError
    from .preflight import RunArgumentError, check_out_dir
    try:
        check_out_dir(folder)
    except RunArgumentError as e:
        return _bad_input(str(e).replace("--out", "--nastran"))
    try:
        from .stages.export_nastran import export_case
    except ImportError as e:
        sys.stderr.write(f"lco: error: writing a NASTRAN deck needs pyNastran "
                         f"(pip install -e \".[nastran]\"): {e}\n")
        return 1
    try:
        files = export_case(case, folder)
    except CaseError as e:
        return _bad_input(str(e))
    print(f"SOL 145 deck: {files.deck}")
    print(f"modes (OP2): {files.modes}")
    return 0


def main(argv=None) -> int:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    from .cases import CaseError, load_case
    from .pipeline import StageFailure, run_case
    try:
        case = load_case(args.case)
    except CaseError as e:
        return _bad_input(str(e))
    if args.command == "check":
        print(f"{args.case}: valid case '{case.name}' ({case.model})")
        return 0
    if args.command == "export":
        return _export(case, args.nastran)
    only, problem = _run_arguments(args)
    if problem:
        return _bad_input(problem)
    import logging
    import matplotlib
    matplotlib.use("Agg")          # figures go to files; no window opens
    # a lost worker's result is reported by the map stage as a finding of its own; the
    # client's "Couldn't gather ... rescheduling" warnings would only precede it
    logging.getLogger("distributed.client").setLevel(logging.ERROR)
    from .progress import Console
    from .reporting.closing import closing_lines
    console = Console(quiet=args.quiet)
    try:
        results = run_case(case, args.out, only=only, workers=args.workers,
                           scheduler=args.scheduler, quiet=args.quiet, log=console.log,
                           console=console)
    except KeyboardInterrupt:
        sys.stderr.write("lco: interrupted; finished stages are kept, rerun to complete\n")
        return 130
    except StageFailure as e:
        sys.stderr.write(f"lco: {e}\n")
        return 1
    except Exception as e:  # anything else: a message, exit 1
        if os.environ.get("LCO_DEBUG"):
            raise
        sys.stderr.write(f"lco: error: {type(e).__name__}: {e}\n(set LCO_DEBUG=1 for a traceback)\n")
        return 1
    sys.stderr.flush()
    print("\n".join(closing_lines(results, args.out, case.freeplay_rad)), flush=True)
    return 0
