"""hb/family_pool.py: the describing-function families traced on worker processes give
the branches of the serial trace (hb.families.trace_branches without an executor): the same
branches, in the same order, with the same ids and points, and the same log lines. On
the typical section (cases/conner1997_typical_section.yaml); the size threshold that
keeps so small a model in-process is lifted for the test."""
import numpy as np

from lco_continuation.cases import load_case
from lco_continuation.hb import families
from lco_continuation.hb.family_pool import _may_join
from lco_continuation.hb.tracing import TraceOptions
from lco_continuation.hb.families import trace_branches
from lco_continuation.stages.processes import process_pool

SPEEDS = np.arange(2.0, 26.01, 0.5)


def test_parallel_families_give_the_serial_branches(monkeypatch):
    from lco_continuation.api import typical_section_model
    case = load_case("cases/conner1997_typical_section.yaml")
    model, hinge = typical_section_model(case), case.hinge_law()
    opts = TraceOptions(harmonics=9)
    serial_log, parallel_log = [], []
    serial, df = trace_branches(model, hinge, SPEEDS, opts, log=serial_log.append)
    assert len(df.families) >= 2 and serial
    monkeypatch.setattr(families, "PARALLEL_MIN_STATES", 0)
    with process_pool(2) as pool:
        parallel, _ = trace_branches(model, hinge, SPEEDS, opts, df=df, log=parallel_log.append, executor=pool)
    assert [(b.id, b.family, len(b)) for b in parallel] == [(b.id, b.family, len(b)) for b in serial]
    for a, b in zip(serial, parallel):
        np.testing.assert_allclose(b.speed, a.speed, rtol=1e-9)
        np.testing.assert_allclose(b.theta_peak, a.theta_peak, rtol=1e-9)
        np.testing.assert_array_equal(b.has_exact_orbit, a.has_exact_orbit)
    assert parallel_log == serial_log


class _Family:
    def __init__(self, mode, lo, hi):
        self.mode, self.speed = mode, np.array([lo, hi])


def test_families_of_one_mode_over_overlapping_speeds_wait_for_each_other():
    assert _may_join(_Family("mode 2 (2)", 30, 80), _Family("mode 2 (1+3)", 60, 150))
    assert not _may_join(_Family("mode 2 (2)", 30, 80), _Family("mode 2 (1+3)", 275, 300))
    assert not _may_join(_Family("mode 2 (2)", 30, 80), _Family("mode 3 (3)", 30, 80))


class _Sized(_Family):
    def __init__(self, mode, lo, hi, hz, n):
        super().__init__(mode, lo, hi)
        self.frequency_hz, self.n = np.array([hz, hz + 1.0]), n

    def __len__(self):
        return self.n


class _InlineExecutor:
    """Runs each job at submission and records the families in the order sent, with
    how many decided branches each carried."""

    def __init__(self):
        self.sent = []

    def submit(self, fn, *args):
        from concurrent.futures import Future
        self.sent.append((args[4].n, len(args[6])))
        f = Future()
        f.set_result(fn(*args))
        return f


def test_the_lowest_frequency_family_starts_first_and_carries_the_branches_decided():
    """Ready families are sent lowest LCO frequency first; one sent after others were
    decided carries their footprints; decisions keep the families' order."""
    from lco_continuation.hb.family_pool import trace_families
    fams = [_Sized("mode 2 (2)", 30, 80, 14.0, 1), _Sized("mode 2 (2)", 60, 150, 16.0, 2),
            _Sized("mode 3 (3)", 130, 180, 50.0, 3), _Sized("mode 2 (1+3)", 275, 300, 30.0, 4)]
    ex, decided = _InlineExecutor(), []
    trace_families(lambda model, hinge, speeds, fam, options, out, log, checks: fam.n, ex, None, None,
                   None, fams, None, lambda fam, lco, checks, logs: decided.append(lco), lambda fam: False,
                   lambda: list(decided))
    # the second waits for the first (one mode, overlapping speeds); the others start at once
    assert ex.sent == [(1, 0), (4, 0), (3, 0), (2, 1)]
    assert decided == [1, 2, 3, 4]


def test_progress_line_without_exact_orbits_says_so():
    """A branch with no exact orbit at the balance's own speed has no error to print: the
    line says so, not 'within nan%'."""
    class Branch:
        has_exact_orbit = np.array([False, False, False])

        def __len__(self):
            return 3
    text = families._error_text(float("nan"), Branch())
    assert "nan" not in text and "0 of 3 points" in text
    Branch.has_exact_orbit = np.array([True, True, False])
    assert families._error_text(0.0123, Branch()) == (
        "theta_peak of the balance within 1.23% of the exact orbits' over 2 of 3 points")
