"""DMIG input (an exported stiffness and mass with the grid and component of each DOF):
PT145's beam model given instead as DMIG matrices of its g-set stiffness and mass (the
CBARs, PBAR, MAT1 and CMASS2 removed) is the same structure: MSC Nastran's six
frequencies (pt145.f06) to 1e-5, in inches and lbf. A DMIG the case does not name is
refused, as is a name the deck lacks."""
import contextlib
import io
from pathlib import Path

import numpy as np
import pytest
import yaml

from lco_continuation.cases import CaseError, load_case
from lco_continuation.cases.deck import imported_model
from lco_continuation.nastran import read_deck
from lco_continuation.nastran.export import _bulk_text
from lco_continuation.nastran.structure import assemble_g
from lco_continuation.structure import direct_modes

ROOT = Path(__file__).resolve().parents[2]
DECK = ROOT / "cases" / "nastran" / "swept_wing_15deg.bdf"
CASE = ROOT / "cases" / "nastran_swept_wing_15deg.yaml"
PT145_MODES_HZ = [39.96147, 236.4137, 250.4423, 701.4011, 703.4198, 1153.105]


def _dmig_deck(path):
    from pyNastran.bdf.bdf import BDF
    bulk = read_deck(DECK)
    Kg, Mg, _ = assemble_g(bulk)
    gids = bulk.grid_ids
    m = BDF(debug=None)
    with contextlib.redirect_stdout(io.StringIO()):
        m.read_bdf(str(DECK), xref=False)
    m.elements.clear(); m.properties.clear(); m.materials.clear(); m.masses.clear()
    m.params.pop("COUPMASS", None)
    for name, A in (("KAAX", Kg), ("MAAX", Mg)):
        U = (A.tocoo())
        keep = (U.row <= U.col) & (U.data != 0.0)           # upper triangle
        dof = lambda d: (int(gids[d // 6]), int(d % 6 + 1))  # noqa: E731
        m.add_dmig(name, 6, 2, 0, 0, None, GCj=[dof(d) for d in U.col[keep]],
                   GCi=[dof(d) for d in U.row[keep]], Real=list(U.data[keep]))
    path.write_text("SOL 145\nCEND\nBEGIN BULK\n" + _bulk_text(m) + "ENDDATA\n")
    return path


def _case(tmp_path, **nastran):
    spec = yaml.safe_load(CASE.read_text())
    spec["nastran"]["deck"] = str(_dmig_deck(tmp_path / "pt145_dmig.bdf"))
    spec["nastran"].update(nastran)
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_pt145_as_dmig_has_nastrans_frequencies(tmp_path):
    case = load_case(_case(tmp_path, stiffness_dmig="KAAX", mass_dmig="MAAX"))
    _, structure, _ = imported_model(case)
    np.testing.assert_allclose(direct_modes(structure, 0.0, 6)[0], PT145_MODES_HZ, rtol=1e-5)


def test_unnamed_dmig_is_refused(tmp_path):
    with pytest.raises(CaseError, match="DMIG KAAX is named by neither"):
        load_case(_case(tmp_path, mass_dmig="MAAX"))


def test_missing_dmig_name_is_refused(tmp_path):
    with pytest.raises(CaseError, match="nastran.stiffness_dmig: the deck has no DMIG 'KXX'"):
        load_case(_case(tmp_path, stiffness_dmig="KXX", mass_dmig="MAAX"))
