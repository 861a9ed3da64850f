"""The reference wing (cases/bae2004_wing_freeplay.yaml) against the study's Table 1 and
Fig. 4 (Bae, Inman & Lee 2004; docs/references.md).

- Table 1, direct solution, K_theta = 400 N m/rad: 15.61, 52.79, 64.33, 86.38 Hz,
  within 3 %, with the characters the study names, identified automatically
  (structure.character): first bending, first torsion, torsion-flapping (the
  flap-dominated mode of the lowest four is the third), second bending.
- Fig. 4: the flap-dominated mode moves from the first to the second mode near
  K_theta = 20 and to the third near 300 N m/rad, within 15 % (the fit's tolerance for
  a value read from a figure); ours are reported in docs/structure.md.
The planform was fitted to the four frequencies and the two switches with the study's
other linear figures (scripts/fit_reference_wing.py --targets all), so the checks verify
the stored case; the characters are not fitted."""
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case
from lco_continuation.structure import build_structure, direct_modes, fictitious_mass_modes
from lco_continuation.structure.character import mode_characters
from lco_continuation.structure.sweep import flap_switches

CASE = Path(__file__).resolve().parents[2] / "cases" / "bae2004_wing_freeplay.yaml"
TABLE1_DIRECT_HZ = np.array([15.61, 52.79, 64.33, 86.38])


@pytest.fixture(scope="module")
def wing():
    return build_structure(load_case(CASE).structure)


def test_table1_direct_frequencies_and_characters(wing):
    f, Q = direct_modes(wing, 400.0, 4)
    assert np.all(np.abs(f / TABLE1_DIRECT_HZ - 1) < 0.03), f
    labels = [c.label for c in mode_characters(wing, Q)]
    assert labels == ["first bending", "first torsion", "torsion-flapping", "second bending"]


def test_fig4_flap_mode_switches(wing):
    basis = fictitious_mass_modes(wing, 8)
    switches, sweep = flap_switches(basis, 1.0, 1e4, 121)
    assert sweep.flap_index[0] == 0                     # rigid flap rotation is lowest at K -> 0
    first = switches[sweep.switch_from == 0]
    second = switches[sweep.switch_from == 1]
    assert first.size == 1 and abs(first[0] / 20.0 - 1) < 0.15, switches
    assert second.size == 1 and abs(second[0] / 300.0 - 1) < 0.15, switches
