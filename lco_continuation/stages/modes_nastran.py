"""Stage ``modes`` of a wing read from a NASTRAN deck (``model: nastran``).

The deck's structure (lco_continuation.nastran, in SI) gives the fictitious-mass basis
(K_theta = 0, M_f on the hinge rotation; ``nastran.n_modes`` modes) and the direct
modes at the case's hinge stiffness, as for the plate wing (stages.modes_wing). Writes:

- ``structure.npz``: ``K`` (= K0, without the hinge spring), ``M`` and ``T`` (g-set
  DOFs = T q, six per grid in its CD axes then the SPOINTs) as CSR parts;
  ``hinge_vector``; ``hinge_stiffness``; ``modes`` the FM basis; ``fm_frequencies_hz``,
  ``fictitious_mass``, ``hinge_inertia``; the grids: ``grid_ids``, ``node_xyz`` (ng, 3)
  m, ``nodes`` (ng, 2) their x, y, ``dof_map`` (ng, 3) the q index of each grid's
  T3, R1, R2 (-1 where not independent).
- ``model.npz`` (merged): ``GM``, ``GC``, ``GK0``, ``hinge_row``.
- plots ``nastran_model.png`` (the imported planform and boxes), ``modes_shapes.png``
  and, with a hinge, ``modes_vs_stiffness.png``.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..cases.deck import imported_model
from ..plotting.nastran import plot_grid_deflections, plot_imported_model
from .modes_wing import _csr, basis_at, basis_section, sweep_section


def element_edges(bulk, structure) -> np.ndarray:
    """(ne, 2) grid indices of the sides of the deck's shells and beams."""
    index = {int(g): i for i, g in enumerate(structure.grid_ids)}
    edges = []
    for nodes in bulk.shells["nodes"]:
        ring = [index[int(g)] for g in nodes if g >= 0]
        edges += [(ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]
    for nodes in bulk.bars["nodes"]:
        edges.append((index[int(nodes[0])], index[int(nodes[1])]))
    return np.array(edges, int).reshape(-1, 2)


def run(ctx) -> dict:
    case = ctx.case
    spec = case.nastran
    bulk, s, grid = imported_model(case)
    n = spec.n_modes
    K_case, basis, f_fm, shapes, f_direct, GC = basis_at(case, s, n, spec.fictitious_mass,
                                                         spec.damping_ratio)
    dof_map = s.dof_map
    arrays = dict(_csr("K", s.K0), **_csr("M", s.M), **_csr("T", s.transform),
                  hinge_vector=s.hinge_vector, hinge_stiffness=np.float64(K_case),
                  modes=basis.Phi, fm_frequencies_hz=basis.fm_frequencies_hz,
                  fictitious_mass=np.float64(basis.fictitious_mass),
                  hinge_inertia=np.float64(s.hinge_inertia), grid_ids=s.grid_ids,
                  node_xyz=s.xyz, nodes=s.xyz[:, :2], dof_map=dof_map)
    ctx.out.save_npz("structure.npz", **arrays)
    ctx.out.update_npz("model.npz", GM=basis.GM, GC=GC, GK0=basis.GK0, hinge_row=basis.hinge_row)

    section = basis_section(s, basis, K_case, f_fm, f_direct, spec.damping_ratio)
    section.update({
        "n_grids": int(s.grid_ids.size),
        "n_elements": int(bulk.shells["eid"].size + bulk.bars["eid"].size),
        "deck": spec.deck, "deck_files": list(bulk.files),
        "units": {"length_m": spec.units.length_m, "force_n": spec.units.force_n}})
    if s.has_hinge:
        section.update(sweep_section(ctx, s, basis, K_case))
        section.update({
            "hinge_element": s.hinge_element,
            "note": f"the highest fictitious-mass mode ({n}) is spoiled by the fictitious mass "
                    "(not a physical mode); keep it in the basis",
            "hinge_angle": "theta = hinge_vector . q: the hinge element's relative rotation "
                           "(CELAS: u(G1, C1) - u(G2, C2)), rad"})
    else:
        section["note"] = ("no hinge: hinge_row is zero and the basis is the structure's "
                           "normal modes (fictitious mass not used)")
    ctx.out.savefig("nastran_model.png", plot_imported_model(
        s.xyz, element_edges(bulk, s), grid.corners, grid.part,
        f"{case.name}: imported from {bulk.path.rsplit('/', 1)[-1]}"))
    w = vertical_deflection(s) @ shapes
    title = (f"{case.name}: fictitious-mass basis at K_theta = {K_case:g} N m/rad"
             if s.has_hinge else f"{case.name}: normal modes")
    ctx.out.savefig("modes_shapes.png", plot_grid_deflections(s.xyz, w, f_fm, 6, title))
    ctx.log(f"[modes] {bulk.path}: {s.grid_ids.size} grids, {s.ndof} DOFs, frequencies "
            "(FM, Hz): " + ", ".join(f"{x:.2f}" for x in f_fm[:6]))
    return section


def vertical_deflection(structure) -> sp.csr_matrix:
    """(ng, ndof) CSR: each grid's basic-z translation over q (its CD components of T
    turned to basic)."""
    T = structure.transform.tocsr()
    ng = structure.grid_ids.size
    out = sp.csr_matrix((ng, structure.ndof))
    for k in range(3):
        rows = T[6 * np.arange(ng) + k]
        out = out + sp.diags(structure.frames[:, 2, k]) @ rows
    return out.tocsr()
