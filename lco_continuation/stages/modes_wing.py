"""Stage ``modes`` of the plate wing (``model: wing``).

Builds the FE model of ``structure`` (lco_continuation.structure), the fictitious-mass
basis (K_theta = 0, M_f on the hinge rotation; ``structure.n_modes`` modes) and the
direct modes at the case's hinge stiffness, and writes:

- ``structure.npz``: ``K`` (= K0, the constrained stiffness WITHOUT the hinge spring:
  the full linear stiffness is ``K + hinge_stiffness h h^T``) and ``M`` as CSR parts
  ``K_data/K_indices/K_indptr/K_shape``, ``M_...``; ``hinge_vector`` h (theta = h . q);
  ``hinge_stiffness``; ``modes`` Phi (ndof, n) the FM basis (the generalized
  coordinates of every later stage: the aerodynamics must use these columns);
  ``fm_frequencies_hz``, ``fictitious_mass``; the mesh: ``nodes`` (nn, 2),
  ``elements`` (ne, 3), ``element_part`` (ne,) 0 wing / 1 control surface,
  ``dof_map`` (nn, 3), ``hinge_dofs``, ``hinge_pairs``, ``transform`` T (3 nn, ndof)
  as CSR parts ``T_...`` (nodal DOFs (w, theta_x, theta_y) = T q).
- ``model.npz`` (merged): ``GM``, ``GC``, ``GK0``, ``hinge_row``. ``GC = 0`` unless
  ``structure.damping_ratio`` zeta > 0: then modal damping on the FM basis at the
  case's hinge stiffness, ``GC = GM V diag(2 zeta omega) V^T GM`` with V the
  GM-normalized eigenvectors of ``GK(K_case) v = omega^2 GM v`` (so every coupled mode
  at that stiffness has damping ratio zeta; at other stiffnesses GC is kept fixed).
  A clean wing has no hinge DOF: ``hinge_row`` is all zeros (the hinge moment has no
  effect), the basis is its normal modes.
- plots ``modes_shapes.png`` (first six modes at the case's stiffness) and
  ``modes_vs_stiffness.png`` (Fig. 4 of the study).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..structure import build_structure, direct_modes, fictitious_mass_modes
from ..structure.character import mode_characters
from ..structure.sweep import hinge_stiffness_sweep


def _csr(prefix: str, A) -> dict:
    A = sp.csr_matrix(A)
    return {f"{prefix}_data": A.data, f"{prefix}_indices": A.indices,
            f"{prefix}_indptr": A.indptr, f"{prefix}_shape": np.array(A.shape)}


def modal_damping(basis, K_theta: float, zeta: float) -> np.ndarray:
    """GC (n, n) giving damping ratio ``zeta`` to every mode of the basis at K_theta."""
    n = basis.n_modes
    if zeta <= 0.0:
        return np.zeros((n, n))
    f, V = basis.eig(K_theta)
    GMV = basis.GM @ V
    return GMV @ np.diag(2.0 * zeta * 2.0 * np.pi * f) @ GMV.T


def basis_at(case, s, n: int, fictitious_mass, damping_ratio: float):
    """The fictitious-mass basis of structure ``s`` and its modes at the case's hinge
    stiffness (0 without a hinge): (K_case, basis, FM frequencies, shapes (FE DOFs x n),
    direct frequencies, modal damping GC)."""
    K_case = float(case.hinge.stiffness) if (case.hinge is not None and s.has_hinge) else 0.0
    basis = fictitious_mass_modes(s, n, fictitious_mass)
    f_fm, V = basis.eig(K_case)
    f_direct, _ = direct_modes(s, K_case, n)
    return K_case, basis, f_fm, basis.Phi @ V, f_direct, modal_damping(basis, K_case, damping_ratio)


def basis_section(s, basis, K_case: float, f_fm, f_direct, damping_ratio: float) -> dict:
    """The results.json ``modes`` entries every structure gives: frequencies of the
    fictitious-mass basis and of the full model at the case's hinge stiffness, their
    differences, the spoiled mode, the DOFs and the damping ratio."""
    n = basis.n_modes
    return {
        "frequencies_hz": f_fm, "direct_frequencies_hz": f_direct, "n_modes": n,
        "hinge_stiffness": K_case,
        "fm_error_percent": 100.0 * (f_fm / np.where(f_direct > 0, f_direct, 1.0) - 1.0),
        "fm_spoiled_mode": n if s.has_hinge else None,
        "ndof": s.ndof, "damping_ratio": float(damping_ratio),
    }


def sweep_section(ctx, s, basis, K_case: float) -> dict:
    """The hinge-stiffness sweep of the basis (modes_vs_stiffness.png) and the entries of
    a structure with a hinge: fictitious mass, hinge inertia, the flap mode's switches."""
    n = basis.n_modes
    sweep = hinge_stiffness_sweep(basis, np.geomspace(1.0, 1e4, 121), n_track=min(4, n))
    sweep_d = sweep.as_dict()
    ctx.out.savefig("modes_vs_stiffness.png", sweep.plot(case_stiffness=K_case))
    return {"fictitious_mass": basis.fictitious_mass, "hinge_inertia": s.hinge_inertia,
            "fm_base_frequencies_hz": basis.fm_frequencies_hz,
            "flap_mode_switches": sweep_d["flap_mode_switches"],
            "stiffness_sweep": {"stiffness": sweep.stiffness,
                                "frequencies_hz": sweep.frequencies_hz[:, :min(6, n)],
                                "flap_mode": sweep_d["flap_mode"]}}


def run(ctx) -> dict:
    case = ctx.case
    spec = case.structure
    s = build_structure(spec)
    n = spec.n_modes
    K_case, basis, f_fm, shapes, f_direct, GC = basis_at(case, s, n, spec.fictitious_mass,
                                                         spec.damping_ratio)
    # the flap-dominated mode is looked for among the lowest four (the study's Fig. 4)
    k4 = min(4, n)
    chars = mode_characters(s, shapes[:, :k4]) + \
        (mode_characters(s, shapes[:, k4:], mark_flap=False) if n > k4 else [])

    T = s.transform
    arrays = dict(_csr("K", s.K0), **_csr("M", s.M), **_csr("T", T),
                  hinge_vector=s.hinge_vector, hinge_stiffness=np.float64(K_case),
                  modes=basis.Phi, fm_frequencies_hz=basis.fm_frequencies_hz,
                  fictitious_mass=np.float64(basis.fictitious_mass),
                  nodes=s.mesh.nodes, elements=s.mesh.triangles, element_part=s.mesh.part,
                  dof_map=s.dof_map, hinge_dofs=s.hinge_dofs, hinge_pairs=s.mesh.hinge_pairs,
                  hinge_axis=s.hinge_axis, hinge_inertia=np.float64(s.hinge_inertia))
    ctx.out.save_npz("structure.npz", **arrays)
    ctx.out.update_npz("model.npz", GM=basis.GM, GC=GC, GK0=basis.GK0, hinge_row=basis.hinge_row)

    section = basis_section(s, basis, K_case, f_fm, f_direct, spec.damping_ratio)
    section.update({"mode_characters": [c.as_dict() for c in chars],
                    "n_elements": int(s.mesh.triangles.shape[0])})
    labels = [c.label for c in chars]
    if s.has_hinge:
        section.update(sweep_section(ctx, s, basis, K_case))
        section.update({
            "flap_mode": int(np.argmax([c.flap_dominated for c in chars])) + 1,
            "note": f"the highest fictitious-mass mode ({n}) is spoiled by the fictitious mass "
                    "(not a physical mode; seed paper, Table 1); keep it in the basis",
            "hinge_angle": "theta = hinge_vector . q: mean relative rotation of the control "
                           "surface about the hinge axis over the actuator fitting, rad, "
                           "trailing edge down"})
    else:
        section["note"] = ("clean wing: no hinge DOF; hinge_row is zero and the basis is the "
                           "wing's normal modes (fictitious mass not used)")
    title = (f"{case.name}: fictitious-mass basis at K_theta = {K_case:g} N m/rad"
             if s.has_hinge else f"{case.name}: normal modes")
    ctx.out.savefig("modes_shapes.png", s.plot_modes(shapes, f_fm, labels, 6, title))
    ctx.log(f"[modes] {s.ndof} DOFs, frequencies (FM, Hz): "
            + ", ".join(f"{x:.2f}" for x in f_fm[:6]))
    return section
