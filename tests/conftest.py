"""Shared fixtures. The reference wing's linear chain (modes, aero, rfa: about 20 s) is
built once per pytest session and shared read-only by the modules that need it; so are
the whole reference wing run (every stage, on top of that chain: about 3 min) and the
whole typical-section run (about 30 s)."""
import os

# the same single-threaded BLAS as the ``lco`` command (cli.py), so tests see the
# numbers users get; must be set before numpy is first imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import shutil  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

from lco_continuation.cases import load_case  # noqa: E402
from lco_continuation.pipeline import run_case  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WING_CASE = ROOT / "cases" / "bae2004_wing_freeplay.yaml"
SECTION_CASE = ROOT / "cases" / "conner1997_typical_section.yaml"


#: fixtures shared by every test of a pytest session, each built once per process: with pytest-xdist (``--dist loadgroup``)
#: the tests that use one run in the same worker
SHARED = {"reference_wing_rfa": "reference_wing", "reference_wing_run": "reference_wing",
          "section_run": "section_run"}


def pytest_collection_modifyitems(config, items):
    for item in items:
        groups = {SHARED[f] for f in getattr(item, "fixturenames", ()) if f in SHARED}
        if groups:
            item.add_marker(pytest.mark.xdist_group(sorted(groups)[0]))


@pytest.fixture(scope="session")
def reference_wing_rfa(tmp_path_factory):
    """(case, run directory, results) of cases/bae2004_wing_freeplay.yaml after the rfa
    stage. Tests must not write into the directory."""
    out = tmp_path_factory.mktemp("reference_wing")
    case = load_case(WING_CASE)
    res = run_case(case, out, only=["rfa"], quiet=True, log=lambda m: None)
    return case, out, res


@pytest.fixture(scope="session")
def reference_wing_run(reference_wing_rfa, tmp_path_factory):
    """(case, run directory, results) of every stage of cases/bae2004_wing_freeplay.yaml
    (report included), continued from a copy of :func:`reference_wing_rfa`'s directory
    (its modes, aero and rfa stages are reused). Tests must not write into it."""
    case, rfa_dir, _ = reference_wing_rfa
    out = tmp_path_factory.mktemp("reference_wing_run") / "run"
    shutil.copytree(rfa_dir, out)
    res = run_case(case, out, quiet=True, log=lambda m: None)
    return case, out, res


@pytest.fixture(scope="session")
def section_run(tmp_path_factory):
    """(case, run directory, results) of every stage of
    cases/conner1997_typical_section.yaml (report included). Tests must not write into it."""
    out = tmp_path_factory.mktemp("section_run")
    case = load_case(SECTION_CASE)
    res = run_case(case, out, quiet=True, log=lambda m: None)
    return case, out, res
