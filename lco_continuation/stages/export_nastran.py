"""``lco export CASE --nastran DIR``: the SOL 145 deck of a ``model: wing`` case
(lco_continuation.nastran.export) at the case's hinge stiffness, speeds, Mach, density
and reduced frequencies, with its aero stage's boxes."""
from __future__ import annotations

from pathlib import Path

from ..aero import grid_for_case
from ..cases import CaseError
from ..nastran.deck import DeckError
from ..nastran.export import FlutterSetup, write_sol145
from ..structure import build_structure
from .aero_wing import reference_semichord


def export_case(case, out_dir) -> Path:
    """Write ``<out_dir>/<case name>.bdf``; CaseError for a case that is not a plate wing
    or a mass that is not on a node."""
    if case.model != "wing":
        raise CaseError(f"model: export --nastran writes plate-wing cases (model: wing); "
                        f"this case is {case.model!r}")
    spec = case.structure
    structure = build_structure(spec)
    grid = grid_for_case(case)
    setup = FlutterSetup(
        mach=float(case.flight.mach), density=float(case.flight.density),
        speeds=tuple(float(v) for v in case.flight.speeds.values()),
        reduced_frequencies=tuple(float(k) for k in case.aero.reduced_frequencies),
        b_ref=reference_semichord(case), symmetry=case.aero.symmetry,
        hinge_stiffness=float(case.hinge.stiffness) if case.hinge is not None else 0.0,
        n_modes=int(spec.n_modes))
    mat = spec.material
    try:
        return write_sol145(Path(out_dir) / f"{case.name}.bdf", structure, grid,
                            (mat.youngs_modulus, mat.poisson, mat.density), spec.thickness,
                            [(m.x, m.y, m.mass) for m in spec.masses], setup,
                            title=f"{case.name} (lco_continuation export)")
    except DeckError as e:
        raise CaseError(str(e)) from None
