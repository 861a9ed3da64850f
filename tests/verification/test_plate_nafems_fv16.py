"""NAFEMS FV16, cantilevered thin square plate: 10 m x 10 m x 0.05 m, E = 200 GPa,
nu = 0.3, rho = 8000 kg/m^3, clamped along one edge (docs/references.md).

All six reference frequencies (0.421, 1.029, 2.582, 3.306, 3.753, 6.555 Hz) are compared
within 1 % at a 16 x 16 mesh. These references equal the Barton/Leissa beam-function
Ritz values, which are upper bounds: the converged mode-1 value is 0.418 Hz (0.7 %
below 0.421) and mode 4's reference lies 0.95 % above its converged value (lambda =
27.199), so 1 % leaves little margin there. Modes 1-5 are therefore also compared, within
0.1 %, with the converged frequency parameters of test_plate_cantilever.py scaled to the
FV16 data (the discrepancy with the NAFEMS values is in the reference, not in the
model)."""
import numpy as np

from lco_continuation.cases.structure import WingStructure
from lco_continuation.structure import build_structure, direct_modes

NAFEMS_HZ = np.array([0.421, 1.029, 2.582, 3.306, 3.753, 6.555])
LAMBDA = np.array([3.4710, 8.5064, 21.284, 27.199, 30.955])
E, NU, RHO, H, A = 200e9, 0.3, 8000.0, 0.05, 10.0


def test_fv16():
    spec = WingStructure.model_validate({
        "material": {"youngs_modulus": E, "density": RHO, "poisson": NU}, "thickness": H,
        "planform": {"root_chord": A, "tip_chord": A, "semi_span": A},
        "mesh": {"chordwise": 16, "spanwise": 16}})
    f, _ = direct_modes(build_structure(spec), 0.0, 6)
    assert np.all(np.abs(f / NAFEMS_HZ - 1) < 0.01), f
    D = E * H ** 3 / (12 * (1 - NU ** 2))
    converged_hz = LAMBDA / A ** 2 * np.sqrt(D / (RHO * H)) / (2 * np.pi)
    assert np.all(np.abs(f[:5] / converged_hz - 1) < 1e-3), (f[:5], converged_hz)
