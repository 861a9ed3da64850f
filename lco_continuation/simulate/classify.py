"""Classification of a time response: decay, LCO, periodic, aperiodic, divergent
(the response types of Bae, Inman & Lee 2004, Figs. 7 and 15, and of Conner et al.
1997, Sec. 5), its dominant frequencies and its peak hinge angle.

The criteria (docs/time_domain.md states them with their reasons):

1. The transient is discarded: the analysis window is the last ``window_fraction``
   (default one half) of the record.
2. ``divergent``: |theta| passed the divergence limit (the record stops there), or the
   oscillation amplitude grows by more than ``trend_factor`` (2x) across the window.
3. ``decay``: the amplitude at the end of the window is below ``decay_floor`` (1e-3)
   times the hinge scale delta, or it falls by more than ``trend_factor`` across the
   window, or the motion stays in one region of the hinge law for the whole window and
   that region's linear system is asymptotically stable (it can only decay there).
4. Otherwise the motion is sustained. Its local maxima and minima of theta (prominence
   above ``prominence`` x the range) are tested for repetition after p = 1, 2, ...,
   ``max_multiple`` maxima: values within ``repeat_tol`` x the amplitude and intervals
   within ``repeat_tol`` x their mean. ``lco``: repeats after one maximum (one period,
   constant amplitude); ``periodic``: after p > 1 (several harmonics or a
   subharmonic); where the maxima do not repeat within ``max_multiple`` (a ripple of a
   structural mode near a harmonic of the orbit puts more maxima of similar height in
   one period), theta itself is tested for repetition after m = 1..max_multiple periods
   of its dominant frequency (``lco`` for m = 1, ``periodic`` for m > 1); ``aperiodic``:
   no repetition (quasi-periodic or chaotic).

Spectrum: Hann-windowed, zero-padded FFT of theta minus its mean over the window, peaks
refined by parabolic interpolation of the log magnitude (Quinn 1994 style estimator);
the amplitude is (max - min) / 2 over each quarter of the window.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

from .simulation import SimulationStatus

RESPONSES = ("decay", "lco", "periodic", "aperiodic", "divergent")


@dataclass(frozen=True)
class ClassifierOptions:
    """Settings of :func:`classify` (dimensionless unless stated)."""

    window_fraction: float = 0.5
    decay_floor: float = 1e-3
    trend_factor: float = 2.0
    repeat_tol: float = 1e-2
    max_multiple: int = 8
    prominence: float = 0.05
    n_frequencies: int = 3


@dataclass(frozen=True, eq=False)
class Response:
    """Classified response.

    ``response`` one of RESPONSES; ``frequency_hz`` the dominant spectral frequency of
    theta in the window (None for a motion at rest); ``frequencies_hz`` the main
    spectral peaks, strongest first; ``period`` s and ``fundamental_hz`` = 1/period for
    lco and periodic motion, ``period_multiple`` the maxima per period (where they do
    not repeat within max_multiple: the periods of the dominant frequency after which
    theta itself repeats; ``reason`` says which); ``theta_peak``
    rad, max |theta| in the window (over the whole record for a motion stopped at the
    divergence limit or growing more than 2x across the window);
    ``amplitude_trend`` ln(amplitude at the end / at the start of the window);
    ``window`` (t0, t1) s; ``reason`` the criterion that decided; ``family`` and
    ``branch_match`` when the LCO was matched to a continued branch.
    """

    response: str
    frequency_hz: Optional[float]
    frequencies_hz: Tuple[float, ...]
    period: Optional[float]
    fundamental_hz: Optional[float]
    period_multiple: Optional[int]
    theta_peak: float
    amplitude_trend: float
    window: Tuple[float, float]
    reason: str
    family: Optional[str] = None
    branch_match: Optional[dict] = field(default=None)

    def with_family(self, match: Optional[dict]) -> "Response":
        if not match:
            return self
        return replace(self, family=match["family"], branch_match=match)


def spectrum(t, theta):
    """One-sided amplitude spectrum of a uniformly sampled signal (mean removed, Hann
    window, zero-padded to 8x): returns (frequencies Hz, magnitudes)."""
    t = np.asarray(t, float)
    y = np.asarray(theta, float) - np.mean(theta)
    n = y.size
    if n < 4:
        return np.zeros(1), np.zeros(1)
    dt = (t[-1] - t[0]) / (n - 1)
    w = np.hanning(n)
    nfft = 8 * (1 << int(np.ceil(np.log2(n))))
    mag = np.abs(np.fft.rfft(y * w, nfft)) * 2.0 / w.sum()
    return np.fft.rfftfreq(nfft, dt), mag


def spectral_peaks(f, mag, count=3, rel_height=0.1):
    """Frequencies (Hz) of the strongest ``count`` spectral peaks above ``rel_height``
    x the largest, refined by parabolic interpolation of log magnitude."""
    if mag.size < 3 or not np.any(mag > 0):
        return ()
    top = mag.max()
    idx, _ = find_peaks(mag, height=rel_height * top)
    if idx.size == 0:
        idx = np.array([int(np.argmax(mag))])
    idx = idx[np.argsort(mag[idx])[::-1]][:count]
    out = []
    df = f[1] - f[0]
    for i in idx:
        if 0 < i < mag.size - 1 and np.all(mag[i - 1:i + 2] > 0):
            a, b, c = np.log(mag[i - 1:i + 2])
            den = a - 2 * b + c
            off = 0.5 * (a - c) / den if den != 0 else 0.0
            out.append(float(f[i] + np.clip(off, -0.5, 0.5) * df))
        else:
            out.append(float(f[i]))
    return tuple(out)


def _extrema(t, y, prominence):
    """Local maxima of y (values and times refined by a parabola through 3 samples)."""
    idx, _ = find_peaks(y, prominence=prominence)
    idx = idx[(idx > 0) & (idx < y.size - 1)]
    if idx.size == 0:
        return np.empty(0), np.empty(0)
    a, b, c = y[idx - 1], y[idx], y[idx + 1]
    den = a - 2 * b + c
    off = np.where(den != 0, 0.5 * (a - c) / np.where(den != 0, den, 1.0), 0.0)
    off = np.clip(off, -0.5, 0.5)
    dt = t[1] - t[0]
    return t[idx] + off * dt, b - 0.25 * (a - c) * off


def _repeat_error(times, values, p, amp):
    """Largest relative mismatch after p extrema: of the values (over ``amp``) and of
    the intervals (over their mean); inf if there are too few extrema."""
    if values.size < 2 * p + 2:
        return np.inf, None
    dv = np.abs(values[p:] - values[:-p]).max() / amp
    T = times[p:] - times[:-p]
    return max(dv, (T.max() - T.min()) / T.mean()), float(T.mean())


def _period_test(tmax, vmax, tmin, vmin, amp, o):
    """Smallest p after which the extrema repeat (see the module docstring): the
    mismatch over the second half of the window is within repeat_tol, or within
    10 x repeat_tol and at most half that of the first half (a transient that is still
    converging onto the orbit); for p > 1 it must also be well below (x0.2) the
    mismatch of every smaller multiple, so that a slow modulation that happens to
    line up after p maxima is not taken for a period-p orbit. Returns
    (p, period, mismatch) or None."""
    def halves(t, v):
        k = t.size // 2
        return (t[:k], v[:k]), (t[k:], v[k:])
    errs = []
    for p in range(1, o.max_multiple + 1):
        e2, T = 0.0, None
        e1 = 0.0
        for tt, vv in ((tmax, vmax), (tmin, vmin)):
            if tt.size < 2 * p + 2 and tt is tmin:
                continue
            (ta, va), (tb, vb) = halves(tt, vv)
            eb, Tb = _repeat_error(tb, vb, p, amp)
            ea, _ = _repeat_error(ta, va, p, amp)
            e2, e1 = max(e2, eb), max(e1, ea)
            T = Tb if T is None else T
        errs.append(e2)
        if T is None or not np.isfinite(e2):
            break
        ok = e2 <= o.repeat_tol or (e2 <= 10 * o.repeat_tol and e2 <= 0.5 * e1)
        if ok and (p == 1 or e2 <= 0.2 * min(errs[:-1])):
            return p, T, e2
    return None


def _shifted(y, shift: float, n: int) -> np.ndarray:
    """y(i + shift) for i = 0..n-1 (samples; cubic Lagrange interpolation between the
    four samples around each point; ``shift`` >= 1 and n + shift + 2 <= y.size)."""
    k = int(np.floor(shift))
    a = shift - k
    w = (-a * (a - 1) * (a - 2) / 6, (a + 1) * (a - 1) * (a - 2) / 2,
         -(a + 1) * a * (a - 2) / 2, (a + 1) * a * (a - 1) / 6)
    return sum(wj * y[k - 1 + j:k - 1 + j + n] for j, wj in enumerate(w))


def _signal_mismatch(y, shift: float, amp: float) -> Tuple[float, float]:
    """Largest |y(t + shift) - y(t)| / ``amp`` over the first and the second half of
    the samples where the shifted signal lies inside ``y`` (shift in samples)."""
    n = y.size - int(np.ceil(shift)) - 2
    if n < 8:
        return np.inf, np.inf
    d = np.abs(_shifted(y, shift, n) - y[:n]) / amp
    return float(d[:n // 2].max()), float(d[n // 2:].max())


def _signal_period_test(tw, yw, f_dom, amp, o):
    """Smallest m after which theta itself repeats, m = 1..max_multiple periods of the
    dominant frequency ``f_dom`` (the lag refined around m / f_dom to the smallest
    mismatch over the window's second half): within repeat_tol, and for m > 1 at most
    0.2 x every smaller m's (no allowance for a transient still converging, which
    :func:`_period_test` makes: over 1-2 s of the reference wing at 210 m/s,
    theta0/delta = 1.6, an aperiodic motion lines up to 5 % after three periods). For
    orbits with several maxima per period of similar height (a ripple from a structural
    mode near a harmonic of the LCO), which the maxima do not resolve within
    max_multiple. Returns (m, period, mismatch) or None."""
    dt = (tw[-1] - tw[0]) / (tw.size - 1)
    rel = 0.5 / max(f_dom * (tw[-1] - tw[0]), 1.0)
    errs = []
    for m in range(1, o.max_multiple + 1):
        s0 = m / f_dom / dt
        if not 1.0 <= s0 <= 0.5 * yw.size:
            break
        # the lag's uncertainty from the frequency's, half a spectral bin at most
        lo, hi = max(1.0, s0 * (1 - rel)), s0 * (1 + rel)
        best = minimize_scalar(lambda s: _signal_mismatch(yw, s, amp)[1], bounds=(lo, hi),
                               method="bounded", options={"xatol": 1e-3})
        e2 = _signal_mismatch(yw, float(best.x), amp)[1]
        errs.append(e2)
        if e2 <= o.repeat_tol and (m == 1 or e2 <= 0.2 * min(errs[:-1])):
            return m, float(best.x) * dt, e2
    return None


def classify(sim, system=None, options: ClassifierOptions = ClassifierOptions()) -> Response:
    """Classify a :class:`~lco_continuation.simulate.simulation.SimulationResult`.

    ``system``: the PiecewiseAffineSystem of the run (enables the "stays in a stable
    region" decay criterion)."""
    o = options
    t, th = sim.t, sim.theta
    scale = sim.theta_scale
    t1 = float(t[-1]) if t.size else 0.0
    t0 = t1 - o.window_fraction * t1
    sel = t >= t0
    tw, yw = t[sel], th[sel]
    f, mag = spectrum(tw, yw)
    freqs = spectral_peaks(f, mag, o.n_frequencies)
    rng = float(yw.max() - yw.min()) if yw.size else 0.0
    moving = rng > 1e-12 * scale
    fdom = freqs[0] if (freqs and moving) else None
    quarters = np.array_split(yw, 4) if yw.size >= 8 else [yw]
    amps = np.array([(q.max() - q.min()) / 2 for q in quarters if q.size])
    trend = float(np.log(amps[-1] / amps[0])) if amps.size and amps[0] > 0 and amps[-1] > 0 else 0.0
    peak = float(np.abs(yw).max()) if yw.size else 0.0
    base = dict(frequency_hz=fdom, frequencies_hz=freqs if moving else (), period=None,
                fundamental_hz=None, period_multiple=None, amplitude_trend=trend,
                window=(float(t0), t1))

    if sim.status is SimulationStatus.FAILED:
        # classify what was integrated, saying that the record is cut short
        inner = classify(replace(sim, status=SimulationStatus.COMPLETED), system, options)
        return replace(inner, reason=f"record cut short ({sim.reason}); {inner.reason}")
    if sim.status is SimulationStatus.DIVERGED:
        return Response(response="divergent", theta_peak=float(np.abs(th).max()),
                        reason=sim.reason, **base)
    if trend > np.log(o.trend_factor):
        return Response(response="divergent", theta_peak=float(np.abs(th).max()),
                        reason=f"amplitude grows {np.exp(trend):.3g}x over the window", **base)
    if amps.size and amps[-1] < o.decay_floor * scale:
        return Response(response="decay", theta_peak=peak,
                        reason=f"amplitude {amps[-1] / scale:.2e} x delta at the end "
                               f"(< {o.decay_floor:g})", **base)
    if trend < -np.log(o.trend_factor):
        return Response(response="decay", theta_peak=peak,
                        reason=f"amplitude falls {np.exp(-trend):.3g}x over the window", **base)
    if sim.breakpoints.size and not np.any(sim.switch_times >= t0):
        return _linear_response(system, th[-1], trend, peak, base)
    amp = rng / 2
    prom = o.prominence * rng
    tmax, vmax = _extrema(tw, yw, prom)
    tmin, vmin = _extrema(tw, -yw, prom)
    if tmax.size or tmin.size:
        peak = max(peak, float(np.abs(np.concatenate((vmax, vmin))).max()))
    if tmax.size < 6:
        return Response(response="aperiodic", theta_peak=peak,
                        reason=f"only {tmax.size} maxima in the window: record too short to "
                               f"test repetition", **base)
    found, unit = _repetition(tw, yw, (tmax, vmax, tmin, vmin), fdom, amp, o)
    if found is None:
        return Response(response="aperiodic", theta_peak=peak,
                        reason=f"no repetition within {o.max_multiple} maxima"
                               + (f" or {o.max_multiple} periods of {fdom:.4g} Hz" if fdom else "")
                               + f" (tolerance {o.repeat_tol:g})", **base)
    p, T, err = found
    base.update(period=T, fundamental_hz=1.0 / T, period_multiple=p)
    # peak over the last period, from the refined extrema (sampling-independent)
    ext = np.concatenate((vmax[tmax >= t1 - T], -vmin[tmin >= t1 - T]))
    peak = float(np.abs(ext).max()) if ext.size else float(np.abs(th[t >= t1 - T]).max())
    kind = "lco" if p == 1 else "periodic"
    what = _repeat_text(unit, p, fdom, tmax.size * T / (t1 - t0))
    return Response(response=kind, theta_peak=peak,
                    reason=f"repeats after {what} (mismatch {err:.1e})", **base)


def _linear_response(system, theta_end: float, trend: float, peak: float, base: dict) -> Response:
    """The verdict on a window without a switch: the motion is linear (one region of the
    hinge law), so it is not a limit cycle; it decays or grows with that region's
    linear system (its eigenvalues where ``system`` is given, else theta's trend)."""
    where = "no switch in the window"
    if system is not None:
        region = int(np.searchsorted(np.asarray(system.breakpoints, float), theta_end))
        sigma = float(np.linalg.eigvals(system.A[region]).real.max())
        where += f", linear in region {region} (max Re lambda = {sigma:.3g} 1/s)"
        if sigma < 0:
            return Response(response="decay", theta_peak=peak, reason=where, **base)
    if trend > 0:
        return Response(response="divergent", theta_peak=peak,
                        reason=where + f"; theta grows {np.exp(trend):.3g}x over the window", **base)
    return Response(response="decay", theta_peak=peak,
                    reason=where + f"; theta does not grow ({np.exp(trend):.3g}x over the window)", **base)


def _repetition(tw, yw, extrema, f_dom, amp, o):
    """``((p, period, mismatch) or None, unit)``: the maxima test (:func:`_period_test`
    on ``extrema`` = (tmax, vmax, tmin, vmin), unit "maxima"), else theta's own
    repetition after periods of the dominant frequency (:func:`_signal_period_test`,
    unit "periods")."""
    found = _period_test(*extrema, amp, o)
    if found is None and f_dom:
        return _signal_period_test(tw, yw, f_dom, amp, o), "periods"
    return found, "maxima"


def _repeat_text(unit: str, p: int, f_dom, maxima_per_period: float) -> str:
    """What the motion repeats after, as the reason says it: p maxima, or (``unit``
    "periods", the signal test) p periods of the dominant frequency."""
    if unit == "maxima":
        return "each maximum" if p == 1 else f"{p} maxima"
    return (f"{'one period' if p == 1 else f'{p} periods'} of its dominant frequency "
            f"{f_dom:.4g} Hz (theta itself; {maxima_per_period:.3g} maxima per period)")


@dataclass(frozen=True, eq=False)
class BranchCurve:
    """A continued LCO branch as responses are matched against it: ``speed`` (m/s),
    ``frequency_hz`` and ``theta_peak`` (rad) per point (NaN where unknown), ``stable``
    per point (True, False or None), its ``family`` and ``branch`` id."""
    family: Optional[str]
    branch: object
    speed: np.ndarray
    frequency_hz: np.ndarray
    theta_peak: np.ndarray
    stable: tuple


def match_branch(response: Response, speed: float, branches: Sequence[BranchCurve],
                 tolerance: float = 0.05) -> Optional[dict]:
    """The continued branch an LCO lies on: the branch point (linearly interpolated in
    speed between neighbouring points of ``branches``) closest in fundamental frequency
    and theta_peak, if both agree within ``tolerance`` (relative). Returns {family,
    branch, speed, frequency_hz, theta_peak, frequency_error, amplitude_error, stable}
    (errors relative) or None."""
    if response.response not in ("lco", "periodic") or not branches:
        return None
    return match_orbit(speed, response.fundamental_hz or response.frequency_hz, response.theta_peak,
                       branches, tolerance)


def match_orbit(speed: float, frequency_hz: float, theta_peak: float, branches: Sequence[BranchCurve],
                tolerance: float = 0.05) -> Optional[dict]:
    """:func:`match_branch` for a periodic orbit given by its ``speed``, ``frequency_hz``
    and ``theta_peak`` (rad)."""
    f, a = frequency_hz, theta_peak
    if not f or not a:
        return None
    best = None
    for br in branches:
        s, fr, th = br.speed, br.frequency_hz, br.theta_peak
        for j in range(s.size - 1):
            s0, s1 = s[j], s[j + 1]
            if not (np.isfinite(s0) and np.isfinite(s1) and min(s0, s1) <= speed <= max(s0, s1)):
                continue
            w = 0.0 if s1 == s0 else (speed - s0) / (s1 - s0)
            fb = (1 - w) * fr[j] + w * fr[j + 1]
            ab = (1 - w) * th[j] + w * th[j + 1]
            if not (np.isfinite(fb) and np.isfinite(ab)):
                continue
            ef, ea = (f - fb) / fb, (a - ab) / ab
            err = max(abs(ef), abs(ea))
            if best is None or err < best[0]:
                stable = br.stable[j], br.stable[j + 1]
                best = (err, {"family": br.family, "branch": br.branch,
                              "speed": float(speed), "frequency_hz": float(fb),
                              "theta_peak": float(ab), "frequency_error": float(ef),
                              "amplitude_error": float(ea),
                              "stable": stable[0] if stable[0] == stable[1] else None})
    if best is None or best[0] > tolerance:
        return None
    return best[1]
