"""Public NASTRAN decks against MSC Nastran's published SOL 145 output (docs/validation.md,
"NASTRAN decks"; the decks are written out again from the published model data,
docs/nastran.md, "Public decks").

- cases/nastran/swept_wing_15deg.bdf: MSC Nastran test problem PT145 (NASA TN D-1824
  model D), run by MSC Nastran 2020 (the f06 in pyNastran's repository,
  models/aero/pt145.f06): six normal modes (CBAR, CORD2R, CD, PS, CMASS2) and the KE-method
  flutter of three modes at Mach 0.45. The KE table's damping crosses zero between
  k = 0.1429 (6112.9 in/s, g = +0.0109, 134.25 Hz) and k = 0.1667 (5831.8 in/s, g =
  -0.0172, 149.42 Hz): 6004 in/s = 152.51 m/s, 140.12 Hz by linear interpolation in g
  (152.87 m/s, 139.67 Hz by a quadratic through the three nearest points). The same model
  is NASA's public-domain NASTRAN's demonstration problem D10-02-3A (nasa/NASTRAN-95,
  inp/d10023a.inp, rigid format 10 with the PK method; its output demoout/d10023a.out,
  page 25): point 2 crosses zero damping between 5980 in/s (g = -0.014727, 141.727 Hz)
  and 6100 in/s (g = +0.027509, 135.913 Hz): 6021.8 in/s = 152.95 m/s, 139.70 Hz by
  linear interpolation (its six frequencies, page 20, are MSC's to 2e-6).
- cases/nastran/two_mode_flutter.bdf: pyNastran's models/aero/2_mode_flutter, run by MSC
  Nastran 2005 r2 (0012_flutter.f06): two modes (lumped CQUAD4 masses, RBE2, CELAS2) and
  the PKNL flutter at Mach 0.5: zero damping between (0.4042 kg/m^3, 149.18 m/s, g =
  -0.0245, 6.240 Hz) and (0.4222 kg/m^3, 149.95 m/s, g = +0.1450, 6.103 Hz): 0.4068
  kg/m^3, 149.29 m/s, 6.22 Hz by linear interpolation; the case is at that density.
- cases/nastran/open_jet_plate.bdf: the cantilevered flat plate of ASML-OSU/plate_flutter
  (Zhao, Prince & Kapania, AIAA 2025-0418), run by MSC Nastran 2023.3
  (Sol145/sol145e_pk_openjet_nomodaldamp.f06): ten normal modes (CQUAD4, consistent
  masses; page 13) and the PK flutter of ten modes at Mach 0.1, density ratio 0.967 (page
  117): point 2 (the first torsion mode) crosses zero damping between 16.3167 m/s (g =
  -0.016869, 11.5286 Hz) and 16.7267 m/s (g = +0.0073000, 11.2361 Hz): 16.603 m/s,
  11.324 Hz by linear interpolation; point 1 (first bending) becomes a real root whose
  eigenvalue crosses zero between 21.6487 m/s (-0.74032 1/s) and 22.0589 m/s (+0.29434
  1/s, page 115): divergence at 21.942 m/s. Our plate elements are not MSC's (DKT bending,
  docs/nastran.md "Elements"), so the modes are compared to 3 % as the flutter is.

Tolerance of the flutter comparisons: 3 %, as the acceptance of the NASTRAN import asks.
"""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.cases.deck import imported_model
from lco_continuation.pipeline import run_case
from lco_continuation.structure import direct_modes

ROOT = Path(__file__).resolve().parents[2]
SWEPT = ROOT / "cases" / "nastran_swept_wing_15deg.yaml"
TWO_MODE = ROOT / "cases" / "nastran_two_mode_flutter.yaml"
PLATE = ROOT / "cases" / "nastran_open_jet_plate.yaml"

#: MSC Nastran's real eigenvalues, Hz (pt145.f06, "CYCLES")
PT145_MODES_HZ = [39.96147, 236.4137, 250.4423, 701.4011, 703.4198, 1153.105]
#: 0012_flutter.f06
TWO_MODE_MODES_HZ = [2.667090, 10.62820]
PT145_FLUTTER = (0.0254 * 6004.2, 140.12)          # m/s, Hz
PT145_FLUTTER_PK_NASTRAN95 = (0.0254 * 6021.8, 139.70)
TWO_MODE_FLUTTER = (149.29, 6.22)
#: sol145e_pk_openjet_nomodaldamp.f06, "CYCLES" of the ten modes used
PLATE_MODES_HZ = [4.345702, 17.07300, 27.12146, 56.37861, 76.38702, 100.1968, 111.0661,
                  138.7220, 155.0437, 188.4396]
PLATE_FLUTTER = (16.603, 11.324)                   # m/s, Hz
PLATE_DIVERGENCE = 21.942                          # m/s

#: one pytest-xdist worker for the module, so that each module fixture (the open-jet
#: plate's flutter run: about 1 min) is built once per pytest run, not once per worker
pytestmark = pytest.mark.xdist_group("nastran_decks")


def _frequencies(path, n):
    case = load_case(path)
    _, structure, _ = imported_model(case)
    return direct_modes(structure, 0.0, n)[0]


def test_pt145_normal_modes():
    """Bending, torsion and second bending of the swept beam model to 1e-5 (the f06
    prints seven digits)."""
    np.testing.assert_allclose(_frequencies(SWEPT, 6), PT145_MODES_HZ, rtol=1e-5)


def test_two_mode_wing_normal_modes():
    np.testing.assert_allclose(_frequencies(TWO_MODE, 2), TWO_MODE_MODES_HZ, rtol=1e-5)


@pytest.fixture(scope="module")
def pt145_flutter(tmp_path_factory):
    out = tmp_path_factory.mktemp("pt145")
    return run_case(load_case(SWEPT), out, only=["flutter"], quiet=True, log=lambda m: None)["flutter"]


@pytest.fixture(scope="module")
def two_mode_flutter(tmp_path_factory):
    out = tmp_path_factory.mktemp("two_mode")
    return run_case(load_case(TWO_MODE), out, only=["flutter"], quiet=True,
                    log=lambda m: None)["flutter"]


def test_pt145_flutter_within_3_percent(pt145_flutter):
    """p-k (the crosscheck) and the root locus on the rational aerodynamics: speed and
    frequency within 3 % of MSC Nastran's KE flutter (measured: +1.6 %, -2.6 %)."""
    V, f = PT145_FLUTTER
    for r in (pt145_flutter["crosscheck"], pt145_flutter):
        assert r["speed"] == pytest.approx(V, rel=0.03)
        assert r["frequency_hz"] == pytest.approx(f, rel=0.03)


def test_pt145_flutter_within_3_percent_of_nastran95_pk(pt145_flutter):
    """p-k and the root locus within 3 % of NASTRAN-95's PK crossing on the same model
    (demonstration problem D10-02-3A; measured: p-k +1.3 %, -2.3 %)."""
    V, f = PT145_FLUTTER_PK_NASTRAN95
    for r in (pt145_flutter["crosscheck"], pt145_flutter):
        assert r["speed"] == pytest.approx(V, rel=0.03)
        assert r["frequency_hz"] == pytest.approx(f, rel=0.03)


def test_two_mode_flutter_speed_within_3_percent(two_mode_flutter):
    """p-k speed within 3 % of MSC Nastran's PKNL crossing (measured: -1.9 %)."""
    V, _ = TWO_MODE_FLUTTER
    for r in (two_mode_flutter["crosscheck"], two_mode_flutter):
        assert r["speed"] == pytest.approx(V, rel=0.03)


@pytest.mark.xfail(strict=True, reason="the two-mode wing's flutter frequency is 5.75 Hz "
                   "against MSC Nastran's 6.22 Hz (-7.5 %): the crossing is a near-coalescence "
                   "of the 5.8 and 6.2 Hz roots, and the pitch mode's aerodynamic damping at "
                   "low density is 27 % larger than NASTRAN's (g = -0.0066 against -0.0052 at "
                   "0.0179 kg/m^3, 152.4 m/s), a gap not yet explained (docs/nastran.md)")
def test_two_mode_flutter_frequency_within_3_percent(two_mode_flutter):
    _, f = TWO_MODE_FLUTTER
    assert two_mode_flutter["crosscheck"]["frequency_hz"] == pytest.approx(f, rel=0.03)


def test_open_jet_plate_normal_modes():
    """Ten modes of the 10 x 20 CQUAD4 plate within 3 % of MSC Nastran's (measured: the
    first four within 0.41 %, all within 1.9 %)."""
    np.testing.assert_allclose(_frequencies(PLATE, 10), PLATE_MODES_HZ, rtol=0.03)


@pytest.fixture(scope="module")
def plate_flutter(tmp_path_factory):
    out = tmp_path_factory.mktemp("plate")
    return run_case(load_case(PLATE), out, only=["flutter"], quiet=True,
                    log=lambda m: None)["flutter"]


@pytest.mark.slow
def test_open_jet_plate_flutter_within_3_percent(plate_flutter):
    """p-k and the root locus: speed and frequency of the first torsion mode's flutter
    within 3 % of MSC Nastran's PK crossing (measured: p-k +1.5 %, -1.2 %)."""
    V, f = PLATE_FLUTTER
    for r in (plate_flutter["crosscheck"], plate_flutter):
        assert r["mode"].startswith("mode 2")
        assert r["speed"] == pytest.approx(V, rel=0.03)
        assert r["frequency_hz"] == pytest.approx(f, rel=0.03)


@pytest.mark.slow
def test_open_jet_plate_divergence_within_3_percent(plate_flutter):
    """The root locus's divergence (a real root through zero) within 3 % of the speed
    where MSC Nastran's point 1 real root crosses zero (measured: -0.06 %)."""
    div = [c for c in plate_flutter["crossings"] if c["kind"] == "divergence"]
    assert div and div[0]["speed"] == pytest.approx(PLATE_DIVERGENCE, rel=0.03)
