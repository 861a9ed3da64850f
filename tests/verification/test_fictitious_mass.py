"""Fictitious-mass (FM) modes against the direct solution (Karpel & Newman 1988; Bae,
Inman & Lee 2004, item 2 and Table 1 of docs/references.md).

On the reference wing (cases/bae2004_wing_freeplay.yaml) with the default fictitious
mass (1000 x the control surface's hinge inertia), for n = 6, 8, 10, 12 FM modes and
K_theta = 400, 1000, 3000 N m/rad: the lowest n - 2 FM frequencies within 0.2 % of the
direct ones. As in the study's Table 1 the highest FM frequency is spoiled
by the fictitious mass's local distortion (checked: more than 10 % too high). Also
the method's identities: GM = I - M_f hinge_row^T hinge_row, GK0 diagonal, and the
lowest base mode (K_theta = 0) is the rigid flap rotation at zero frequency."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.structure import build_structure, direct_modes, fictitious_mass_modes

CASE = Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_freeplay.yaml"
STIFFNESSES = (400.0, 1000.0, 3000.0)


@pytest.fixture(scope="module")
def wing():
    return build_structure(load_case(CASE).structure)


@pytest.fixture(scope="module")
def direct(wing):
    return {K: direct_modes(wing, K, 12)[0] for K in STIFFNESSES}


@pytest.mark.parametrize("n", [6, 8, 10, 12])
def test_fm_frequencies_match_direct(wing, direct, n):
    basis = fictitious_mass_modes(wing, n)
    for K in STIFFNESSES:
        fm = basis.frequencies_hz(K)
        err = np.abs(fm[:n - 2] / direct[K][:n - 2] - 1)
        assert np.all(err < 2e-3), (n, K, err)
        assert fm[n - 1] > 1.1 * direct[K][n - 1]


def test_fm_identities(wing):
    basis = fictitious_mass_modes(wing, 8)
    Mf = basis.fictitious_mass
    assert Mf == pytest.approx(1000.0 * wing.hinge_inertia)
    h = basis.hinge_row
    assert basis.GM == pytest.approx(np.eye(8) - Mf * np.outer(h, h), abs=1e-9)
    assert basis.GK0 == pytest.approx(np.diag(np.diag(basis.GK0)), abs=1e-6 * basis.GK0.max())
    assert basis.fm_frequencies_hz[0] < 1e-3 * basis.fm_frequencies_hz[1]
    rigid = wing.flap_rotation
    phi = basis.Phi[:, 0]
    cos = abs(phi @ (wing.M @ rigid)) / np.sqrt((phi @ (wing.M @ phi)) * (rigid @ (wing.M @ rigid)))
    assert cos == pytest.approx(1.0, abs=1e-6)
    # K_theta = 0 from the FM basis: the rigid flap mode stays at zero frequency
    assert basis.frequencies_hz(0.0)[0] < 1e-3
