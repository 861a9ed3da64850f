"""The typical section (cases/conner1997_typical_section.yaml) for unit tests: its model,
hinge law and describing-function families, and a harmonic-balance point of its lowest
LCO family (the one-harmonic seed at 1.5 delta, 66.6 rad/s and 10.5 m/s, corrected at
fixed theta1)."""
import numpy as np

from lco_continuation.continuation import correct
from lco_continuation.hb import HarmonicBalance


def balance_point(model, hinge, harmonics: int):
    """(hb, u, p) of the corrected point with ``harmonics`` H."""
    hb = HarmonicBalance(model, hinge, harmonics=harmonics, omega_scale=66.0)
    u0, p0 = hb.seed(1.5 * hinge.freeplay, 66.6, 10.5)
    con = np.zeros(hb.n_unknowns + 1)
    con[1] = 1.0
    u, p, ok, _, _ = correct(hb.continuation_problem(), u0, p0, constraint=con)
    assert ok
    return hb, u, p


def section_families(speeds):
    """(model, hinge law, describing-function families over ``speeds``) of the case."""
    from lco_continuation.api import typical_section_model
    from lco_continuation.cases import load_case
    from lco_continuation.nonlinear.describing import describing_function_branches
    case = load_case("cases/conner1997_typical_section.yaml")
    model, hinge = typical_section_model(case), case.hinge_law()
    return model, hinge, describing_function_branches(model, hinge, speeds)
