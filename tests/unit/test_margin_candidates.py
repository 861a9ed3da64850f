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
