"""Square cantilever plate (clamped on one edge), nu = 0.3: DKT + cubic consistent mass
against the converged frequency parameters lambda = omega a^2 sqrt(rho h / D) =
3.4710, 8.5064, 21.284, 27.199, 30.955 (converged Ritz values, 0.6 % below the upper
bound on mode 1; Barton 1951 / Leissa 1969 beam-function values 3.492, 8.525, 21.43,
27.33, 31.11 are upper bounds, docs/references.md). Tolerance 0.5 % at the finest mesh (16 x 16 cells);
observed convergence order of the largest error over the five modes at least 1.8 on
both refinements (the DKT's frequencies converge as O(h^2))."""
import numpy as np
import pytest

from lco_continuation.cases.structure import WingStructure
from lco_continuation.structure import build_structure, direct_modes

LAMBDA = np.array([3.4710, 8.5064, 21.284, 27.199, 30.955])
E, NU, RHO, H, A = 70e9, 0.3, 2700.0, 0.01, 1.0
D = E * H ** 3 / (12 * (1 - NU ** 2))


def square_plate_lambdas(n):
    spec = WingStructure.model_validate({
        "material": {"youngs_modulus": E, "density": RHO, "poisson": NU}, "thickness": H,
        "planform": {"root_chord": A, "tip_chord": A, "semi_span": A},
        "mesh": {"chordwise": n, "spanwise": n}})
    f, _ = direct_modes(build_structure(spec), 0.0, 5)
    return 2 * np.pi * f * A ** 2 * np.sqrt(RHO * H / D)


@pytest.fixture(scope="module")
def errors():
    return {n: np.abs(square_plate_lambdas(n) / LAMBDA - 1.0) for n in (4, 8, 16)}


def test_finest_mesh_within_half_percent(errors):
    assert np.all(errors[16] < 5e-3), errors[16]


def test_observed_convergence_order(errors):
    e = [errors[n].max() for n in (4, 8, 16)]
    rates = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all(rates >= 1.8), rates
