"""scripts/fit_reference_wing.py's LCO proxies (--lco-targets): the crossing selection
picks LCO 1 as the lowest-K restabilizing crossing of the bending-flapping window and
LCO 2 as the highest-K restabilizing crossing of the hump window, ignoring
destabilizing crossings and crossings outside the windows; a missing crossing gives a
finite residual, larger than any in-tolerance miss."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fit():
    spec = importlib.util.spec_from_file_location("fit_reference_wing",
                                                  ROOT / "scripts" / "fit_reference_wing.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_selection_picks_the_restabilizing_window_crossings(fit):
    crossings = [                       # (K, f Hz, restabilizing as K rises, root)
        (4.0, 8.0, True, 0),            # below LCO 1's frequency window
        (9.2, 19.8, True, 1),           # LCO 1
        (21.0, 18.0, True, 1),          # a later restabilizing one: not the lowest K
        (25.0, 19.0, False, 1),         # destabilizing
        (59.0, 49.3, False, 2),         # hump onset (destabilizing)
        (237.0, 57.2, True, 2),         # an inner restabilizing crossing
        (336.7, 62.6, True, 2),         # LCO 2: the hump's end, highest K
        (700.0, 61.0, True, 3),         # beyond the hump window
    ]
    lco1, lco2 = fit.select_lco(crossings)
    assert lco1 == (9.2, 19.8)
    assert lco2 == (336.7, 62.6)


def test_missing_crossings_give_finite_large_residuals(fit):
    assert fit.select_lco([(59.0, 49.3, False, 2)]) == (None, None)
    r = fit.lco_residuals((None, (300.0, 60.9)))
    assert np.all(np.isfinite(r))
    assert r[1] == pytest.approx(0.0)
    in_tolerance = fit.LCO_WEIGHT * math.log(1.05)
    assert r[0] > 10 * in_tolerance


def test_weight_follows_the_tolerance_convention(fit):
    # Table 1: weight 1 at 3 %; Fig. 5 minima: 0.3 at 10 %; the LCO proxies: 5 %
    assert fit.LCO_WEIGHT * 0.05 == pytest.approx(0.03)
    assert fit.LCO_WEIGHT * math.log(fit.LCO_HZ[0] * 1.05 / fit.LCO_HZ[0]) == pytest.approx(
        fit.lco_residuals(((10.0, fit.LCO_HZ[0] * 1.05), (300.0, fit.LCO_HZ[1])))[0])
