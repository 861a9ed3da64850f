"""periodic.correspondence.align: the monotone match of an approximate branch to an exact
one, on curves with sheets close together where the nearest point is on the wrong
sheet (the situation next to a pair of folds), in both orientations and with the exact
curve longer than the approximate one; the window around a match, which reaches across a
cluster of short steps (an exact branch at a switching-sequence change) but not across a
fold."""
import numpy as np

from lco_continuation.periodic.correspondence import _significant_intervals, _window, align


def _s_curve(s):
    """A curve in (value, peak) whose peak rises, falls and rises again while the value
    drifts by little: three sheets at one peak, 1e-3 apart in value and far apart along
    the curve (the shape of a branch between two close folds in the normalised plane)."""
    return np.column_stack([0.002 * s, s + 0.3 * np.sin(3 * np.pi * s)])


def test_match_follows_the_sheets_where_the_nearest_point_does_not():
    s_exact = np.linspace(-0.2, 1.2, 281)
    exact = _s_curve(s_exact)
    s_pts = np.linspace(0.0, 1.0, 60)
    # the approximate branch: the same curve shifted (its folds a little off), so that
    # a point next to a fold is nearer in the plane to the next sheet's points
    pts = _s_curve(s_pts) + np.array([0.0003, 0.004])
    idx, cost = align(pts, exact)
    assert np.all(np.diff(idx) >= 0)
    # each point matched within a few exact points (0.005 apart) of its own place
    assert np.abs(s_exact[idx] - s_pts).max() <= 0.025
    assert np.isclose(cost, np.hypot(*(pts - exact[idx]).T).sum())
    # while the plane's nearest point lies on another sheet for some points
    nearest = np.argmin(np.hypot(pts[:, None, 0] - exact[None, :, 0], pts[:, None, 1] - exact[None, :, 1]), axis=1)
    assert np.abs(s_exact[nearest] - s_pts).max() > 0.3


def test_reversed_exact_branch_matches_in_reverse():
    s_exact = np.linspace(-0.2, 1.2, 281)
    exact = _s_curve(s_exact)[::-1]
    s_pts = np.linspace(0.0, 1.0, 60)
    pts = _s_curve(s_pts) + np.array([0.0003, 0.004])
    idx, _ = align(pts, exact)
    assert np.all(np.diff(idx) <= 0)
    assert np.abs(s_exact[::-1][idx] - s_pts).max() <= 0.025


def test_single_point_matches_its_nearest():
    exact = _s_curve(np.linspace(0, 1, 101))
    idx, cost = align(np.array([[0.0, 0.5]]), exact)
    d = np.hypot(exact[:, 0], exact[:, 1] - 0.5)
    assert idx[0] == int(np.argmin(d)) and np.isclose(cost, d.min())


def _cluster_branch(turn: bool):
    """A branch in (value, peak) with regular steps of 0.1 and, after point 10, eight
    steps of 1e-4 (the steps after a switching-sequence change); with ``turn`` the value
    reverses within them (a fold)."""
    v = list(np.arange(11) * 0.1)
    dv = [1e-4, 1e-4, -1e-4, -1e-4, -1e-4, -1e-4, -1e-4, -1e-4] if turn else [1e-4] * 8
    for d in dv:
        v.append(v[-1] + d)
    sign = -1.0 if turn else 1.0
    v += list(v[-1] + sign * 0.1 * np.arange(1, 11))
    return np.column_stack([v, np.linspace(1.0, 1.1, len(v))])


def test_window_reaches_across_a_cluster_of_short_steps():
    E = _cluster_branch(turn=False)
    sig = _significant_intervals(E)
    assert not sig[10:18].any() and sig[:10].all() and sig[18:].all()
    # matched at the cluster's start: two regular intervals on each side, the cluster between
    assert _window(sig, 10, 2) == (8, 20)
    # away from it the window is two intervals each side
    assert _window(sig, 4, 2) == (2, 6)
    assert _window(sig, 0, 2) == (0, 2) and _window(sig, len(E) - 1, 2) == (len(E) - 3, len(E) - 1)


def test_window_does_not_reach_across_a_fold_among_short_steps():
    E = _cluster_branch(turn=True)
    sig = _significant_intervals(E)
    assert sig[11] and sig[12]                       # the intervals on either side of the turn
    # the short step before the turn is skipped, the two at the turn count: the window
    # ends one interval beyond the fold, as a window of regular steps would
    assert _window(sig, 10, 2) == (8, 13)


def test_an_exact_branch_without_points_says_how_it_ended():
    """An exact branch whose start failed both ways has no points: every balance point
    read from it gets no orbit and a reason naming that end (no exception)."""
    from lco_continuation.periodic.branch import BranchEnd, ExactBranch
    from lco_continuation.periodic.correspondence import orbits_along
    end = (BranchEnd.START_FAILED, "Newton residual 3e-02 after 12 iterations")
    empty = ExactBranch(np.array([]), (), (), np.array([]), np.array([]), np.array([], int), (), (), (end, end))
    out = orbits_along(empty, [10.0, 11.0], [1e-3, 1.1e-3], [0.1, 0.1], 1.0, 1e-3)
    assert len(out) == 2
    for at in out:
        assert at.orbit is None and at.reason == ("the exact branch has no points (start_failed: Newton "
                                                  "residual 3e-02 after 12 iterations)")


def _thin_loop(s):
    """A closed curve in (value, peak): two sheets 0.04 apart in peak joined by folds at
    value -1 and 1 (the shape of an isola between two folds, in the normalised plane);
    the upper sheet where sin(s) > 0."""
    return np.column_stack([np.cos(s), 0.2 * np.cos(s) + 0.02 * np.sin(s)])


def _sheet_kept(s_matched, s_points, away: float = 0.3):
    """Whether each point away from the folds (|sin s| > ``away``) is matched on its own
    sheet."""
    far = np.abs(np.sin(s_points)) > away
    return np.sign(np.sin(s_matched[far])) == np.sign(np.sin(s_points[far]))


def test_closed_loop_matched_across_its_first_point():
    """An exact loop traced from one place and an approximate isola from another, its
    sheets moved up by 0.025 sin(s)^2 (more than half their spacing: the nearest-point
    rule puts the lower sheet's points on the upper one). Matched as a closed curve,
    every point away from the folds lands on its own sheet and its window holds its
    match's intervals, across the laps' junction; matched as an open curve, the order
    of the two starts cannot be kept and points land on the wrong sheet."""
    from lco_continuation.periodic.correspondence import matches
    s_exact = 4.0 + np.linspace(0.0, 2 * np.pi, 201)[:-1]
    exact = _thin_loop(s_exact)
    s_pts = 1.0 + np.linspace(0.0, 2 * np.pi, 80)[:-1]
    pts = _thin_loop(s_pts) + np.column_stack([0 * s_pts, 0.025 * np.sin(s_pts) ** 2])
    nearest = np.argmin(np.hypot(*(pts[:, None, :] - exact[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert not _sheet_kept(s_exact[nearest], s_pts).all()
    got = matches(pts, exact, closed=True)
    place = np.array([i for i, _ in got])
    assert _sheet_kept(s_exact[place], s_pts).all()
    for i, k in got:
        assert k.min() >= 0 and k.max() <= len(exact) - 2          # the junction is no interval
        assert i in k or i - 1 in k
    # a point at the exact curve's last point: its window goes on across the junction
    # to the first intervals
    ((i, k),) = matches(exact[-1:], exact, closed=True)
    assert i == len(exact) - 1 and set(k) == {len(exact) - 3, len(exact) - 2, 0, 1}
    open_place = np.array([i for i, _ in matches(pts, exact, closed=False)])
    assert not _sheet_kept(s_exact[open_place], s_pts).all()


def test_closed_loop_match_takes_each_sheet_once():
    """An approximate isola much thinner than the exact loop and lying along its upper
    sheet (both its sheets nearer that sheet than the lower one): matched over one lap,
    its lower sheet still lands on the exact lower sheet, not on the upper one a second
    time."""
    from lco_continuation.periodic.correspondence import matches
    s_exact = 4.0 + np.linspace(0.0, 2 * np.pi, 201)[:-1]
    exact = _thin_loop(s_exact)
    s_pts = 1.0 + np.linspace(0.0, 2 * np.pi, 80)[:-1]
    pts = np.column_stack([np.cos(s_pts), 0.2 * np.cos(s_pts) + 0.02 + 0.002 * np.sin(s_pts)])
    place = np.array([i for i, _ in matches(pts, exact, closed=True)])
    assert _sheet_kept(s_exact[place], s_pts).all()
