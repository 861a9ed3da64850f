"""Stage ``aero`` of a wing case: panel grid, AIC table, generalized aerodynamic forces.

Reads the case (``aero``, ``flight.mach``, ``flight.density``, the planform), the
modes section (frequencies: the k table of ``aero.k_table: model``, aero.ktable) and the
fictitious-mass modes of structure.npz (``modes``, FE DOFs x modes; the structure is
rebuilt from the case, which is cheap and deterministic). Writes aero.npz (``mach``,
``b_ref``, ``k``, ``panel_corners``, ``aic`` (nk, n, n) complex, ``method``, plus
``panel_part``, ``areas``, ``integration``, ``symmetry``), adds ``k``, ``Q``, ``b_ref``,
``density``, ``mach`` to model.npz, reports the grid's boxes per wavelength at each k
(a warning above the k the grid resolves), and plots aero_grid.png (the boxes with the modes'
downwash) and aero_gaf.png (|Q_ij| and phase against k). With ``aero.richardson`` the
GAF is extrapolated from the case's grid and the grid nested in it (aero/richardson.py);
aero.npz, the plots and the resolution are then the fine grid's.
"""
from __future__ import annotations

import time

import numpy as np

from ..aero import BoxGeometry, aic_table, grid_for_case
from ..aero.ktable import mode_k_max, model_table
from ..aero.gaf import gaf, motion_from_structure
from ..aero.resolution import MIN_BOXES_PER_WAVELENGTH, boxes_per_wavelength, resolution_warning, resolved_k
from ..geometry import WingGeometry
from ..plotting.aero import plot_grid_normalwash


def reference_semichord(case) -> float:
    """b_ref, m: ``aero.b_ref`` or half the mean chord of the planform."""
    if case.aero.b_ref is not None:
        return float(case.aero.b_ref)
    return 0.5 * WingGeometry.from_spec(case.structure).mean_chord


def _mode_labels(structure, modes):
    """'ξi (FM: character)' for each coordinate of the fictitious-mass basis (the
    generalized coordinates of Q; not the modes at the case's stiffness, which the
    modes stage names 'mode i (character)'); characters by structure.character."""
    from ..structure.character import mode_characters
    chars = mode_characters(structure, modes)
    return tuple(f"ξ{i + 1} (FM: {c.label})" for i, c in enumerate(chars))


def stored_modes(ctx, ndof: int, whose: str) -> np.ndarray:
    """The fictitious-mass modes of structure.npz (FE DOFs x modes), checked against the
    ``ndof`` of the structure the aero stage rebuilt (``whose``: "case's", "deck's")."""
    from ..pipeline import StageFailure
    if not ctx.out.exists("structure.npz"):
        raise StageFailure("aero: structure.npz is missing (run the modes stage)")
    modes = ctx.out.load_npz("structure.npz")["modes"]
    if modes.shape[0] != ndof:
        raise StageFailure(f"aero: structure.npz modes have {modes.shape[0]} DOFs, the "
                           f"{whose} structure {ndof}: rerun the modes stage")
    return modes


def table_k(ctx, b_ref: float) -> np.ndarray:
    """The reduced frequencies to tabulate: ``aero.reduced_frequencies``, with
    ``aero.k_table: model`` continued up to ``aero.k_margin`` x the reduced frequency of
    the highest retained mode (the modes section's frequencies, the spoiled
    fictitious-mass mode left out) at the lowest speed (aero.ktable.model_table)."""
    a = ctx.case.aero
    modes = ctx.results.get("modes") or {}
    f = modes.get("frequencies_hz")
    f = [] if f is None else [float(x) for x in f]
    spoiled = modes.get("fm_spoiled_mode")
    if spoiled is not None and len(f) > 1:
        f.pop(int(spoiled) - 1)
    if a.k_table == "given" or not f:
        return np.asarray(a.reduced_frequencies, float)
    top = a.k_margin * mode_k_max(f, b_ref, ctx.case.flight.speeds.start)
    return np.asarray(model_table(a.reduced_frequencies, top), float)


def resolution(ctx, grid, b_ref: float, k) -> dict:
    """The aero section's resolution entries (aero.resolution): ``resolution``
    {boxes per wavelength at each k (null at k = 0), the k the grid resolves, the
    tabulated k above it}, ``boxes_per_wavelength`` at the highest k and
    ``resolution_warning`` (the warning's text, logged, or None)."""
    chords = BoxGeometry.from_corners(grid.corners).chord
    k_res = resolved_k(chords, b_ref)
    warning = resolution_warning(chords, k, b_ref)
    if warning:
        ctx.log(f"[aero] warning: {warning}")
    per = [boxes_per_wavelength(chords, float(x), b_ref) for x in k]
    return {"resolution": {"boxes_per_wavelength": [float(x) if np.isfinite(x) else None for x in per],
                           "min_boxes_per_wavelength": MIN_BOXES_PER_WAVELENGTH, "resolved_k": k_res,
                           "unresolved_k": [float(x) for x in k if x > k_res]},
            "boxes_per_wavelength": float(per[-1]), "resolution_warning": warning}


def tabulate(ctx, grid, b_ref: float, k, motion, labels):
    """The AIC table of ``grid`` at the reduced frequencies ``k`` and the GAF of the
    modes' ``motion`` on it. Returns (the AIC table, the GAF, seconds the table took)."""
    a = ctx.case.aero
    t0 = time.perf_counter()
    table = aic_table(grid.corners, float(ctx.case.flight.mach), k, b_ref, method=a.method,
                      integration=a.integration, symmetry=a.symmetry,
                      near_field_strips=a.near_field_strips)
    t_aic = time.perf_counter() - t0
    return table, gaf(table, motion, grid.areas, labels=labels), t_aic


def write(ctx, grid, b_ref: float, table, result, motion, labels) -> None:
    """aero.npz (``grid``'s boxes and AIC table), the aerodynamics of model.npz (the
    GAF ``result``), aero_grid.png and aero_gaf.png."""
    a = ctx.case.aero
    k, mach = table.k, float(ctx.case.flight.mach)
    ctx.out.save_npz("aero.npz", mach=np.float64(mach), b_ref=np.float64(b_ref), k=k,
                     panel_corners=grid.corners, aic=table.aic, method=np.str_(a.method),
                     panel_part=grid.part, areas=grid.areas,
                     integration=np.str_(a.integration), symmetry=np.str_(a.symmetry))
    ctx.out.update_npz("model.npz", k=k, Q=result.Q, b_ref=np.float64(b_ref),
                       density=np.float64(ctx.case.flight.density), mach=np.float64(mach))
    kshow = float(k[min(len(k) - 1, np.searchsorted(k, 0.5))])
    ctx.out.savefig("aero_grid.png", plot_grid_normalwash(grid, motion, kshow, b_ref,
                                                          range(min(4, motion.n_modes)), labels))
    ctx.out.savefig("aero_gaf.png", result.plot())


def _extrapolated(ctx, structure, modes, b_ref: float, k, labels, coarse_grid, coarse):
    """``aero.richardson``: the GAF extrapolated from the GAF ``coarse`` of the case's grid
    ``coarse_grid`` and the nested grid's (aero.richardson.extrapolated_for_case).
    Returns (the fine grid, its motion, its AIC table, the extrapolated GAF, seconds,
    the results entry)."""
    from dataclasses import replace
    from ..aero.richardson import change_summary, extrapolated_for_case
    rich = ctx.case.aero.richardson
    t0 = time.perf_counter()
    grid, motion, table, fine, Q, resolved = extrapolated_for_case(ctx.case, structure, modes, k, b_ref,
                                                                   coarse_grid, coarse.Q, labels)
    t_aic = time.perf_counter() - t0
    entry = {"refinement": int(rich.refinement), "order": float(rich.order),
             "case_grid_boxes": int(coarse_grid.n), "fine_grid_boxes": int(grid.n),
             "extrapolated_up_to_k": float(np.asarray(k)[resolved].max()),
             **change_summary(coarse.Q, fine.Q, Q, resolved)}
    return grid, motion, table, replace(fine, Q=Q), t_aic, entry


def run(ctx) -> dict:
    from ..structure import build_structure
    case = ctx.case
    a = case.aero
    structure = build_structure(case.structure)
    modes = stored_modes(ctx, structure.ndof, "case's")
    grid = grid_for_case(case)
    motion = motion_from_structure(structure, grid, modes)
    b_ref = reference_semichord(case)
    labels = _mode_labels(structure, modes)
    k = table_k(ctx, b_ref)
    table, result, t_aic = tabulate(ctx, grid, b_ref, k, motion, labels)
    extra = {}
    if a.richardson is not None:
        grid, motion, table, result, t_fine, entry = _extrapolated(ctx, structure, modes, b_ref, k, labels,
                                                                   grid, result)
        ctx.log(f"[aero] Richardson: the case's {entry['case_grid_boxes']} boxes ({t_aic:.2f} s) and {grid.n} nested boxes "
                f"({t_fine:.2f} s), order {entry['order']:g}, extrapolated up to k = "
                f"{entry['extrapolated_up_to_k']:g} (the case grid's resolved k); the largest element "
                f"change from the fine grid {entry['largest_change_fine_to_extrapolated']:.2%}")
        extra = {"richardson": entry}
        t_aic += t_fine
    write(ctx, grid, b_ref, table, result, motion, labels)
    out = table.summary()
    out.update(n_modes=int(motion.n_modes), n_chordwise=int(grid.n_rows),
               n_spanwise=int(grid.n_strips), n_control_surface_panels=int(np.sum(grid.part == 1)),
               **extra, **resolution(ctx, grid, b_ref, table.k))
    ctx.log(f"[aero] {a.method} on {grid.n} boxes ({a.symmetry}), {len(table.k)} reduced "
            f"frequencies in {t_aic:.2f} s; {out['kernel_evaluations']} kernel evaluations")
    return out
