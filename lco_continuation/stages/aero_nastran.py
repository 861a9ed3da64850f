"""Stage ``aero`` of a wing read from a NASTRAN deck: the deck's CAERO1 boxes, the AIC
table and the generalized aerodynamic forces on the fictitious-mass modes of
structure.npz, the modes reaching the boxes through the deck's splines
(lco_continuation.nastran.aero). Writes aero.npz and model.npz as stages.aero_wing does
(``panel_part`` 1 on the AESURF's boxes), and aero_grid.png / aero_gaf.png. b_ref is
``aero.b_ref`` or half the deck's AERO/AEROS reference chord."""
from __future__ import annotations

import numpy as np

from ..cases.deck import imported_model, reference_semichord
from ..nastran import spline_motion
from .aero_wing import resolution, stored_modes, table_k, tabulate, write


def run(ctx) -> dict:
    case = ctx.case
    a = case.aero
    bulk, structure, grid = imported_model(case)
    modes = stored_modes(ctx, structure.ndof, "deck's")
    motion = spline_motion(bulk, structure, grid, modes)
    labels = tuple(f"ξ{i + 1}" for i in range(motion.n_modes))
    b_ref = reference_semichord(case, bulk)
    table, result, t_aic = tabulate(ctx, grid, b_ref, table_k(ctx, b_ref), motion, labels)
    write(ctx, grid, b_ref, table, result, motion, labels)
    out = table.summary()
    out.update(n_modes=int(motion.n_modes), n_panels=int(grid.n),
               n_caero1=len(bulk.caeros), n_splines=len(bulk.splines),
               n_control_surface_panels=int(np.sum(grid.part == 1)),
               **resolution(ctx, grid, b_ref, table.k))
    ctx.log(f"[aero] {a.method} on the deck's {grid.n} boxes ({a.symmetry}), {len(table.k)} reduced "
            f"frequencies in {t_aic:.2f} s")
    return out
