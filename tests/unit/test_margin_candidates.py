"""periodic.certificate._candidates: the brackets of interior extrema of theta that may
hold the margin to a breakpoint. On a theta with a slow part and fast ripples (a switch
excites the structure's high modes), sampled as interior_margin samples it, the bracket
of the true nearest extremum (found on a dense grid) is always kept, and most others are
dropped."""
import numpy as np

from lco_continuation.periodic.certificate import _candidates


def _case(seed):
    rng = np.random.default_rng(seed)
    amp = np.r_[1.0, rng.uniform(0.001, 0.03, 3)]
    omega = np.r_[60.0, rng.uniform(2000.0, 8000.0, 3)]
    phase = rng.uniform(0, 2 * np.pi, 4)

    def theta(t, order=0):
        t = np.asarray(t, float)[:, None]
        return (amp * omega ** order * np.cos(omega * t + phase + order * np.pi / 2)).sum(axis=1)
    curvature = float(np.sum(amp * omega ** 2))
    t = np.linspace(0.0, 0.05, 1 + int(np.ceil(8 * 0.05 * omega.max() / (2 * np.pi))))
    return theta, curvature, t


def test_the_nearest_extremum_is_always_a_candidate():
    dropped = 0
    for seed in range(40):
        theta, curvature, t = _case(seed)
        b = 1.02                                           # the upper breakpoint
        th, d = theta(t), theta(t, 1)
        idx = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))
        # the true extremum of each bracket on a dense grid
        true_gap = np.array([b - theta(np.linspace(t[i], t[i + 1], 2001)).max() for i in idx])
        kept = _candidates(idx, b - th, d, np.diff(t), curvature, np.inf)
        assert idx[int(np.argmin(true_gap))] in kept, seed
        dropped += idx.size - kept.size
        # a nearer margin from an earlier segment keeps fewer, and among them any that
        # could be nearer still
        best = float(true_gap.min()) - 1e-3
        fewer = _candidates(idx, b - th, d, np.diff(t), curvature, best)
        assert set(fewer) <= set(kept)
        assert _candidates(idx, b - th, d, np.diff(t), curvature, -np.inf).size == 0
    assert dropped > 0


class _Flow:
    """theta = a slow descent plus a fast ripple whose slope nearly cancels it at t = 0
    (a switch into a region where theta' is small): a local minimum and maximum both
    inside the first of interior_margin's sample intervals."""

    def theta(self, w, t, order=None):
        t = np.asarray(t, float)
        a, om = 2e-7, 2 * np.pi * 5000.0
        th = -3.0 * t ** 2 - 0.004 * t + a * np.cos(om * t)
        d = -6.0 * t - 0.004 - a * om * np.sin(om * t)
        dd = -6.0 - a * om ** 2 * np.cos(om * t)
        return (th, d, dd) if order is None else (th,)


def test_a_pair_of_extrema_inside_one_sample_interval_is_resolved():
    """periodic.certificate._lobes_resolved: the samples are refined where theta' keeps its
    sign at both ends but the curvature bound allows it to change twice, so the
    derivative's sign changes (the extrema's brackets) appear among the samples."""
    from lco_continuation.periodic.certificate import _lobes_resolved
    fl, t = _Flow(), np.linspace(0.0, 0.01, 21)                  # 5e-4 s apart
    _, d, _ = fl.theta(None, t)
    assert np.all(d < 0)                                          # the lobe is not sampled
    curvature = 6.0 + 2e-7 * (2 * np.pi * 5000.0) ** 2
    tr, _, dr = _lobes_resolved(fl, None, t, curvature)
    dense = np.linspace(0.0, 0.01, 200001)
    true_changes = np.count_nonzero(np.diff(np.sign(fl.theta(None, dense)[1])))
    assert true_changes >= 2
    assert np.count_nonzero(np.diff(np.sign(dr))) == true_changes
    assert tr.size < 200 and set(t) <= set(tr)
