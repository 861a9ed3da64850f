"""Structural matrices of the 3-DOF typical section with a trailing-edge flap (Conner,
Tang, Dowell & Virgin 1997, J. Fluids Struct. 11, Eqs. 1-3; Theodorsen 1935).

Coordinates xi = (h, alpha, beta): plunge h (m, positive DOWN), pitch alpha (rad, nose
up, about the elastic axis x = a b), flap angle beta (rad, trailing edge down, about the
hinge x = c b; the hinge angle theta = beta, ``hinge_row = [0, 0, 1]``). A point at x
aft of mid-chord moves down by h + (x - a b) alpha (+ (x - c b) beta on the flap), so
the kinetic energy gives, per span,

    M = [[m_h,     S_a,                     S_b                   ],
         [S_a,     I_a,                     I_b + b (c - a) S_b   ],
         [S_b,     I_b + b (c - a) S_b,     I_b                   ]]

with the plunge mass m_h (wing, flap and the support blocks that move in plunge only)
different from the mass of wing and flap behind S_a, I_a. K = diag(C_h, C_alpha, C_beta)
per span; ``GK0`` leaves out the flap spring, which the model adds as the hinge law
(``hinge.stiffness`` = C_beta x span, N m/rad). Everything is for ``span`` metres.

Damping as in Conner et al.: the measured damping ratios are applied to the coupled
in-vacuo modes (at the case's hinge stiffness) and transformed back to physical
coordinates, GC = GM Phi diag(2 zeta_i omega_i) Phi^T GM with Phi^T GM Phi = I.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

#: theta = hinge_row . xi: the flap angle beta
HINGE_ROW = np.array([0.0, 0.0, 1.0])
DOF_NAMES = ("plunge", "pitch", "flap")


@dataclass(frozen=True, eq=False)
class SectionStructure:
    """Generalized structural matrices of ``span`` metres of the section (SI):
    ``GM`` (kg, kg m, kg m^2 entries), ``GC``, ``GK0`` (no flap spring), ``hinge_row``,
    the ``hinge_stiffness`` (N m/rad) the damping was built at, the coupled in-vacuo
    ``frequencies_hz`` there, mass-normalized ``mode_shapes`` (3, 3) (columns) and the
    ``mode_dofs`` (dominant DOF of each mode, by kinetic energy)."""

    GM: np.ndarray
    GC: np.ndarray
    GK0: np.ndarray
    hinge_row: np.ndarray
    hinge_stiffness: float
    frequencies_hz: np.ndarray
    mode_shapes: np.ndarray
    mode_dofs: tuple

    def stiffness(self, hinge_stiffness: float) -> np.ndarray:
        """GK = GK0 + K h^T h."""
        return self.GK0 + hinge_stiffness * np.outer(self.hinge_row, self.hinge_row)


def _in_vacuo(GM, GK):
    w2, phi = eigh(GK, GM)
    return np.sqrt(np.clip(w2, 0.0, None)), phi


def section_structure(spec, hinge_stiffness: float) -> SectionStructure:
    """Structural model of the section whose parameters ``spec`` holds (attributes
    semichord, elastic_axis, hinge_position, span, plunge_mass, static_moment_alpha,
    static_moment_beta, inertia_alpha, inertia_beta, stiffness_plunge, stiffness_pitch,
    damping_ratios, as the case's ``typical_section`` section names them), with flap spring ``hinge_stiffness`` (N m/rad, whole span) for the modal
    damping (module docstring)."""
    b, a, c, L = spec.semichord, spec.elastic_axis, spec.hinge_position, spec.span
    Sb = spec.static_moment_beta
    coupling = spec.inertia_beta + b * (c - a) * Sb
    M = np.array([[spec.plunge_mass, spec.static_moment_alpha, Sb],
                  [spec.static_moment_alpha, spec.inertia_alpha, coupling],
                  [Sb, coupling, spec.inertia_beta]])
    GM = L * M
    GK0 = L * np.diag([spec.stiffness_plunge, spec.stiffness_pitch, 0.0])
    GK = GK0 + hinge_stiffness * np.outer(HINGE_ROW, HINGE_ROW)
    omega, phi = _in_vacuo(GM, GK)
    # kinetic-energy share of each DOF in each mode: phi_i (GM phi)_i
    share = phi * (GM @ phi)
    dominant = np.argmax(np.abs(share), axis=0)
    if sorted(dominant) != [0, 1, 2]:
        # two modes dominated by one DOF: fall back to frequency order (h, alpha, beta
        # is the order of Conner's section)
        dominant = np.arange(3)
    zeta = np.asarray(spec.damping_ratios, float)[dominant]
    GC = GM @ phi @ np.diag(2.0 * zeta * omega) @ phi.T @ GM
    GC = 0.5 * (GC + GC.T)
    return SectionStructure(GM=GM, GC=GC, GK0=GK0, hinge_row=HINGE_ROW.copy(),
                            hinge_stiffness=float(hinge_stiffness),
                            frequencies_hz=omega / (2 * np.pi), mode_shapes=phi,
                            mode_dofs=tuple(DOF_NAMES[i] for i in dominant))
