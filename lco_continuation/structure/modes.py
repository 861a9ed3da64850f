"""Normal modes: the fictitious-mass (FM) basis and the direct solution.

Fictitious-mass method (Karpel & Newman 1988; Bae, Inman & Lee 2004, seed paper item 2).
Modes of the base model, hinge spring removed (K_theta = 0) and a large fictitious
rotary inertia M_f (kg m^2) on the hinge rotation theta = h q::

    K0 Phi = (M + M_f h^T h) Phi Lambda,   Phi^T (M + M_f h^T h) Phi = I

are computed once and kept, unchanged, as generalized coordinates q = Phi xi for any
hinge stiffness::

    GM = Phi^T M Phi = I - M_f hinge_row^T hinge_row     (GM_f - Phi^T M_f Phi)
    GK(K_theta) = GK0 + K_theta hinge_row^T hinge_row     (GK_f + Phi^T dK Phi)
    GK0 = Phi^T K0 Phi = Lambda,   hinge_row = h Phi      (theta = hinge_row . xi)

With K_theta = 0 the lowest FM mode is the rigid rotation of the control surface
(zero frequency). The fictitious mass makes the basis carry the local deformation that
a hinge moment produces, so the lowest modes of the coupled system are represented for
every K_theta; the highest retained mode is spoiled (seed paper, Table 1).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .model import StructuralModel

#: shift of the shift-invert eigensolver, (rad/s)^2: slightly negative so that the
#: zero-frequency flap mode of the base model (K_theta = 0) is found and K - sigma M is
#: positive definite
SIGMA = -(2.0 * np.pi * 0.5) ** 2


def _lowest_modes(K, M, n: int) -> Tuple[np.ndarray, np.ndarray]:
    """Lowest n eigenpairs of K x = lambda M x (sparse, shift-invert about SIGMA);
    eigenvalues (n,) in (rad/s)^2, vectors (ndof, n) M-orthonormal."""
    ndof = K.shape[0]
    if n >= ndof - 1 or ndof <= DENSE_DOFS:
        lam, vec = _dense_lowest_modes(K.toarray(), M.toarray(), n)
    else:
        # a fixed starting vector: ARPACK's default is random, which makes the modes (and
        # everything downstream) differ in the last digits from run to run
        v0 = np.random.default_rng(0).standard_normal(ndof)
        lam, vec = spla.eigsh(K.tocsc(), k=n, M=M.tocsc(), sigma=SIGMA, which="LM", v0=v0)
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
    # normalize (eigsh returns M-orthonormal vectors; enforce it and a sign convention)
    norms = np.sqrt(np.einsum("ij,ij->j", vec, M @ vec))
    vec = vec / norms
    big = np.argmax(np.abs(vec), axis=0)
    vec = vec * np.sign(vec[big, np.arange(vec.shape[1])])
    return lam, vec


#: models of at most this many DOFs are solved densely (ARPACK fails on tiny ones)
DENSE_DOFS = 200


def _dense_lowest_modes(K, M, n: int):
    """Lowest n eigenpairs of K x = lambda M x, dense, by the same shift SIGMA: with
    ``K - SIGMA M = L L^T`` the symmetric ``L^-1 M L^-T y = mu y`` has mu = 1 / (lambda -
    SIGMA), so massless DOFs (mu = 0, lambda infinite) are allowed."""
    L = sla.cholesky(K - SIGMA * M, lower=True)
    Li = sla.solve_triangular(L, np.eye(K.shape[0]), lower=True)
    mu, y = sla.eigh(Li @ M @ Li.T)
    order = np.argsort(mu)[::-1][:n]
    mu, y = mu[order], y[:, order]
    if np.any(mu <= 0.0):
        raise ValueError(f"the model has fewer than {n} DOFs with mass")
    return SIGMA + 1.0 / mu, Li.T @ y


def _hz(lam) -> np.ndarray:
    return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)


def direct_modes(structure: StructuralModel, K_theta: float, n: int):
    """Lowest ``n`` modes of the full FE model with hinge stiffness ``K_theta`` (N m/rad).
    Returns (frequencies_hz (n,), shapes (ndof, n), mass-normalized)."""
    lam, vec = _lowest_modes(structure.stiffness(K_theta), structure.M, n)
    return _hz(lam), vec


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Fictitious-mass modal basis (see module docstring).

    ``Phi`` (ndof, n) FM modes; ``fm_frequencies_hz`` (n,) frequencies of the base model
    (K_theta = 0, with M_f); ``GM``, ``GK0`` (n, n); ``hinge_row`` (n,);
    ``fictitious_mass`` kg m^2 (0 for a clean wing, whose basis is its normal modes)."""

    Phi: np.ndarray
    fm_frequencies_hz: np.ndarray
    GM: np.ndarray
    GK0: np.ndarray
    hinge_row: np.ndarray
    fictitious_mass: float

    def __post_init__(self):
        for a in (self.Phi, self.fm_frequencies_hz, self.GM, self.GK0, self.hinge_row):
            a.setflags(write=False)

    @property
    def n_modes(self) -> int:
        return self.Phi.shape[1]

    def GK(self, K_theta: float) -> np.ndarray:
        """GK0 + K_theta hinge_row^T hinge_row, N m/rad-type units."""
        return self.GK0 + K_theta * np.outer(self.hinge_row, self.hinge_row)

    def eig(self, K_theta: float):
        """Frequencies (n,) Hz and eigenvectors (n, n) (GM-normalized) of
        GK(K_theta) v = omega^2 GM v."""
        lam, v = sla.eigh(self.GK(K_theta), self.GM)
        return _hz(lam), v

    def frequencies_hz(self, K_theta: float) -> np.ndarray:
        """Natural frequencies, Hz, at hinge stiffness K_theta from the FM basis."""
        return self.eig(K_theta)[0]

    def shapes(self, K_theta: float) -> np.ndarray:
        """Mode shapes (ndof, n) at K_theta expanded from the basis (Phi v)."""
        return self.Phi @ self.eig(K_theta)[1]


#: default fictitious mass / the control surface's moment of inertia about the hinge.
#: The FM frequencies stop changing (to 4 digits) above about 100 (docs/structure.md,
#: docs/fictitious_mass_table.md) while GM = I - M_f hinge_row^T hinge_row loses about
#: log10(M_f / I_h) + 2 digits (its condition number grows in proportion to M_f): 1000
#: is converged with 11 digits to spare.
FICTITIOUS_MASS_RATIO = 1000.0


def default_fictitious_mass(structure: StructuralModel) -> float:
    """FICTITIOUS_MASS_RATIO x the control surface's hinge inertia, kg m^2."""
    return FICTITIOUS_MASS_RATIO * structure.hinge_inertia


def fictitious_mass_modes(structure: StructuralModel, n_modes: int,
                          fictitious_mass: Optional[float] = None) -> ModalBasis:
    """The FM basis of ``n_modes`` modes with fictitious mass M_f = ``fictitious_mass``
    (kg m^2; None: :func:`default_fictitious_mass`) on the hinge rotation (Karpel &
    Newman 1988; seed paper item 2). For a model without a hinge (clean wing) the basis
    is its lowest normal modes and hinge_row is zero."""
    h = structure.hinge_vector
    if fictitious_mass is None:
        fictitious_mass = default_fictitious_mass(structure)
    if structure.has_hinge:
        hs = sp.csr_matrix(h[None, :])
        M_fm = (structure.M + fictitious_mass * (hs.T @ hs)).tocsr()
    else:
        M_fm = structure.M
        fictitious_mass = 0.0
    lam, Phi = _lowest_modes(structure.K0, M_fm, n_modes)
    hinge_row = h @ Phi
    GM = Phi.T @ (structure.M @ Phi)
    GK0 = Phi.T @ (structure.K0 @ Phi)
    GM = 0.5 * (GM + GM.T)
    GK0 = 0.5 * (GK0 + GK0.T)
    return ModalBasis(Phi=Phi, fm_frequencies_hz=_hz(lam), GM=GM, GK0=GK0,
                      hinge_row=hinge_row, fictitious_mass=float(fictitious_mass))
