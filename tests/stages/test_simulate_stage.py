"""Response maps: a 2-worker dask.distributed cluster on loopback and a resumed run from
the row cache give maps identical to the serial run; the ``simulate`` and ``map`` stages
write what docs/contract.md promises."""
import json
from pathlib import Path

import numpy as np
import pytest

from lco_continuation.cases import load_case, parse_case
from lco_continuation.pipeline import run_case
from lco_continuation.api import typical_section_model
from lco_continuation.simulate.classify import ClassifierOptions
from lco_continuation.simulate.maps import response_map
from lco_continuation.stages.map_rows import RowCache, dask_map, row_key, serial_map

CASE = Path(__file__).resolve().parents[2] / "cases" / "conner1997_typical_section.yaml"
SPEEDS = [6.0, 10.0, 16.0]
THETA0 = [1.0, 4.0]


@pytest.fixture(scope="module")
def section():
    case = load_case(CASE)
    return case, typical_section_model(case), case.hinge_law()


@pytest.fixture(scope="module")
def serial(section):
    _, model, hinge = section
    return response_map(model, hinge, SPEEDS, THETA0, 3.0)


def _same(a, b):
    assert a.response == b.response
    np.testing.assert_array_equal(a.theta_peak, b.theta_peak)
    np.testing.assert_array_equal(a.frequency_hz, b.frequency_hz)
    assert a.reasons == b.reasons


def test_two_worker_cluster_equals_serial(section, serial):
    """LocalCluster(n_workers=2, threads_per_worker=1, processes=True) on 127.0.0.1:
    the same labels and bit-identical theta_peak and frequencies."""
    _, model, hinge = section
    par = response_map(model, hinge, SPEEDS, THETA0, 3.0,
                       map=dask_map(lambda x, row: None, workers=2))
    _same(serial, par)
    assert {"decay", "lco"} <= {v for row in serial.response for v in row}


def test_existing_scheduler_equals_serial(section, serial):
    """``scheduler=ADDRESS``: rows sent to an already running cluster (here a local one
    on loopback, started by the test) give the serial map."""
    from distributed import LocalCluster
    _, model, hinge = section
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        par = response_map(model, hinge, SPEEDS, THETA0, 3.0,
                           map=dask_map(lambda x, row: None, scheduler=cluster.scheduler_address))
    _same(serial, par)


def test_resume_from_row_cache(section, serial, tmp_path):
    """A map stopped after some rows (their cache files written, one more left as a
    half-written temporary file) and rerun reuses the finished rows and equals the
    uninterrupted map; a changed input (duration) changes every row key."""
    _, model, hinge = section
    opts = ClassifierOptions()
    folder = tmp_path / "cache"

    def cache():
        return RowCache(folder, lambda s: row_key(model, hinge, s, THETA0, 3.0, None, opts))
    first = cache()
    response_map(model, hinge, SPEEDS[:2], THETA0, 3.0, map=serial_map(first.store))
    (folder / ".partial.json.tmp").write_text('{"response": ["lco"')
    again_cache = cache()
    rows = again_cache.rows(SPEEDS, len(THETA0))
    assert sorted(rows) == [0, 1]
    computed = []
    again = response_map(model, hinge, SPEEDS, THETA0, 3.0, rows=rows,
                         map=serial_map(lambda s, row: computed.append(s)))
    assert computed == [SPEEDS[2]]
    _same(serial, again)
    assert len(list(folder.glob("*.json"))) == 2
    assert not list(folder.glob(".*.tmp*"))          # the stale temporary file removed
    opts = ClassifierOptions()
    assert row_key(model, hinge, 6.0, THETA0, 3.0, None, opts) != \
        row_key(model, hinge, 6.0, THETA0, 3.5, None, opts)


def test_simulate_and_map_stages(tmp_path):
    """`simulate` and `map` on the typical section: results.json sections with the
    contract's keys (no NaN), sim_<i>.npz with t, x, theta, the plots."""
    data = load_case(CASE).model_dump(mode="python", exclude_none=True)
    data["rfa"]["optimize_lags"] = False
    data["simulate"] = [{"speed": 15.0, "theta0_over_delta": 2.0, "duration": 2.0},
                        {"speed": 30.0, "theta0_over_delta": 2.0, "duration": 5.0},
                        {"speed": 15.0, "theta0_over_delta": 2.0, "duration": 2.0, "method": "RK45"}]
    data["map"] = {"speeds": {"start": 6.0, "stop": 16.0, "step": 5.0},
                   "theta0_over_delta": [1.0, 3.0], "duration": 2.0}
    case = parse_case(data)
    res = run_case(case, tmp_path, only=["simulate", "map"], quiet=True, log=lambda m: None)
    sims = res["simulations"]
    assert [s["response"] for s in sims][1] == "divergent"
    for i, s in enumerate(sims):
        assert {"speed", "theta0_over_delta", "response", "frequency_hz", "theta_peak", "file"} <= set(s)
        with np.load(tmp_path / s["file"]) as z:
            assert {"t", "x", "theta"} <= set(z.files)
            assert z["x"].shape == (z["t"].size, 2 * 3 + 4)
            np.testing.assert_allclose(z["theta"], z["x"][:, 5])      # theta = beta
        assert (tmp_path / f"sim_{i}.png").is_file()
    assert sims[0]["response"] == "lco" and sims[0]["tip_output"].startswith("plunge")
    assert sims[2]["method"] == "RK45" and sims[2]["response"] == "lco"
    assert sims[2]["frequency_hz"] == pytest.approx(sims[0]["frequency_hz"], rel=1e-6)
    m = res["map"]
    assert m["speeds"] == [6.0, 11.0, 16.0] and m["theta0_over_delta"] == [1.0, 3.0]
    assert np.array(m["response"]).shape == (3, 2) and np.array(m["theta_peak"]).shape == (3, 2)
    assert (tmp_path / "map.png").is_file()
    json.loads((tmp_path / "results.json").read_text())      # valid JSON (no NaN)


def test_clean_wing_says_so(tmp_path):
    """Without a control-surface hinge the stages report that they do not apply."""
    from types import MappingProxyType
    from lco_continuation.pipeline import StageContext
    from lco_continuation.stages.simulate import run_map, run_simulate
    from lco_continuation.store import RunDirectory
    data = {"name": "clean", "structure": {"planform": {"root_chord": 1.0, "tip_chord": 0.5,
                                                          "semi_span": 2.0}},
            "flight": {"mach": 0.5, "density": 1.2, "speeds": {"start": 10.0, "stop": 20.0, "step": 5.0}},
            "simulate": [{"speed": 10.0, "theta0_over_delta": 1.0, "duration": 1.0}],
            "map": {"speeds": {"start": 10.0, "stop": 20.0, "step": 5.0}, "theta0_over_delta": [1.0]}}
    ctx = StageContext(case=parse_case(data), out=RunDirectory(tmp_path), results=MappingProxyType({}))
    assert run_simulate(ctx)[0]["status"].startswith("not run")
    assert run_map(ctx)["status"].startswith("not run")
