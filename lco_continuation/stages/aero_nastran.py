"""Stage ``aero`` of a wing read from a NASTRAN deck: the deck's CAERO1 boxes, the AIC
table and the generalized aerodynamic forces on the fictitious-mass modes of
structure.npz, the modes reaching the boxes through the deck's splines
(lco_continuation.nastran.aero). Writes aero.npz and model.npz as stages.aero_wing does
(``panel_part`` 1 on the AESURF's boxes), and aero_grid.png / aero_gaf.png. b_ref is
``aero.b_ref`` or half the deck's AERO/AEROS reference chord."""
from __future__ import annotations

import time

import numpy as np

from ..aero import aic_table
from ..aero.gaf import gaf
from ..cases.deck import imported_model, reference_semichord
from ..nastran import spline_motion
from ..plotting.aero import plot_grid_normalwash


def run(ctx) -> dict:
    from ..pipeline import StageFailure
    case = ctx.case
    a = case.aero
    if not ctx.out.exists("structure.npz"):
        raise StageFailure("aero: structure.npz is missing (run the modes stage)")
    modes = ctx.out.load_npz("structure.npz")["modes"]
    bulk, structure, grid = imported_model(case)
    if modes.shape[0] != structure.ndof:
        raise StageFailure(f"aero: structure.npz modes have {modes.shape[0]} DOFs, the "
                           f"deck's structure {structure.ndof}: rerun the modes stage")
    b_ref = reference_semichord(case, bulk)
    k = np.asarray(a.reduced_frequencies, float)
    mach = float(case.flight.mach)
    t0 = time.perf_counter()
    table = aic_table(grid.corners, mach, k, b_ref, method=a.method,
                      integration=a.integration, symmetry=a.symmetry,
                      near_field_strips=a.near_field_strips)
    t_aic = time.perf_counter() - t0
    motion = spline_motion(bulk, structure, grid, modes)
    labels = tuple(f"ξ{i + 1}" for i in range(motion.n_modes))
    result = gaf(table, motion, grid.areas, labels=labels)
    ctx.out.save_npz("aero.npz", mach=np.float64(mach), b_ref=np.float64(b_ref), k=k,
                     panel_corners=grid.corners, aic=table.aic, method=np.str_(a.method),
                     panel_part=grid.part, areas=grid.areas,
                     integration=np.str_(a.integration), symmetry=np.str_(a.symmetry))
    ctx.out.update_npz("model.npz", k=k, Q=result.Q, b_ref=np.float64(b_ref),
                       density=np.float64(case.flight.density), mach=np.float64(mach))
    nshow = min(4, motion.n_modes)
    kshow = float(k[min(len(k) - 1, np.searchsorted(k, 0.5))])
    ctx.out.savefig("aero_grid.png", plot_grid_normalwash(grid, motion, kshow, b_ref,
                                                          range(nshow), labels))
    ctx.out.savefig("aero_gaf.png", result.plot())
    out = table.summary()
    out.update(n_modes=int(motion.n_modes), n_panels=int(grid.n),
               n_caero1=len(bulk.caeros), n_splines=len(bulk.splines),
               n_control_surface_panels=int(np.sum(grid.part == 1)))
    ctx.log(f"[aero] {a.method} on the deck's {grid.n} boxes ({a.symmetry}), {k.size} reduced "
            f"frequencies in {t_aic:.2f} s")
    return out
