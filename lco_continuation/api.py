"""Python API for scripts.

    from lco_continuation import api
    case = api.load_case("cases/conner1997_typical_section.yaml")
    run = api.run(case, "runs/section", only=["flutter"])
    run.results["flutter"]["speed"]
    model = run.model()                      # AeroelasticModel at any speed / stiffness
    model.state_matrix(20.0, case.hinge.stiffness)

The stages are the same functions ``lco run`` calls; results are the same files.
Library-level objects (FlutterResult, Branch, SimulationResult) with ``.plot()`` come
from the subpackages: :mod:`lco_continuation.flutter`, :mod:`lco_continuation.hb`,
:mod:`lco_continuation.simulate`.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Optional, Union

from .cases import CaseSpec, load_case, parse_case
from .pipeline import STAGES, run_case
from .preflight import check_out_dir, check_run_files, check_scheduler, scheduler_timeout

__all__ = ["load_case", "parse_case", "run", "Run", "STAGES"]


@dataclass(frozen=True)
class Run:
    """A finished run: the case, its directory and results.json as a dictionary."""

    case: CaseSpec
    out: Path
    results: dict

    def model(self):
        """The aeroelastic state-space model of the run (needs the rfa stage)."""
        from .model import AeroelasticModel
        return AeroelasticModel.from_npz(self.out / "model.npz")

    def figures(self):
        """PNG figures the run wrote."""
        return sorted(self.out.glob("*.png"))

    @property
    def report(self) -> Path:
        return self.out / "report.html"


def run(case: Union[CaseSpec, str, Path], out, only: Optional[Iterable[str]] = None,
        workers: Optional[int] = None, scheduler: Optional[str] = None,
        quiet: bool = True) -> Run:
    """Run the stages of ``case`` (a CaseSpec or a path to a case file) into ``out``.
    Bad input raises before any work: :class:`~lco_continuation.cases.CaseError` for the
    case, :class:`~lco_continuation.preflight.RunArgumentError` for ``out`` or
    ``scheduler`` (the checks of ``lco run``)."""
    spec = case if isinstance(case, CaseSpec) else load_case(case)
    check_out_dir(out)
    check_run_files(out)
    if scheduler:
        scheduler = check_scheduler(scheduler, scheduler_timeout())
    log = (lambda m: None) if quiet else print
    results = run_case(spec, out, only=list(only) if only else None, workers=workers,
                       scheduler=scheduler, quiet=quiet, log=log)
    return Run(case=spec, out=Path(out), results=results)
