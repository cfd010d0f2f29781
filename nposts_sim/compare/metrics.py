"""Measured vs simulated road-arm angles: the paper's comparison metrics (pure numpy).

Inputs are each station's suspension coordinate in SI: road-arm angles in rad (results in
deg, the keys below), or a strut vehicle's travel in m (results in mm: the keys with
``_mm`` for ``_deg``, :func:`metric_keys`; ``analysis.unit`` says which, from the layout,
:func:`comparison_unit`), arrays ``(n, n_posts)`` in the rig's post order
(rig/layout.py; L1..L6, R1..R6 on the reference rig; ``layout=`` a RigLayout, default the
default rig's: the labels and the left/right pairs follow it) (1-D
arrays are accepted by the single-metric functions); every result is in degrees or
percent. NaN samples are masked: a sample of arm j is used only where both the measured
and the simulated value are finite.

Definitions (docs/bag-mapping.md and the report repeat them):

* ``rms_error_deg`` = sqrt(mean((sim - meas)^2)) over every valid sample of the aligned
  record; overall: pooled over all arms' valid samples.
* ``offset_deg`` = mean(sim - meas) over the same samples: the static part of the error (a
  different rest angle, e.g. from the torsion bars' stiffness spread); overall: the RMS over
  the arms' offsets, weighted by their sample counts, so that overall
  rms^2 = offset^2 + dynamic^2 holds as it does per arm.
* ``dynamic_rms_error_deg`` = sqrt(rms^2 - offset^2): the RMS of the error about its mean,
  the part of the error that moves with the excitation.
* ``peak_error_deg`` = max |sim - meas| over the same samples; overall: max over arms.
* ``correlation``: Pearson's r over the same samples (NaN when a signal is constant);
  overall: mean of the per-arm r.
* Steady-state window [t0, t1]: harmonic runs: from the end of the ramp-up to the start
  of the ramp-down, t0 = t_start + ramp_s, t1 = t_start + duration_s - ramp_s
  (defaults t_start = 0, ramp_s = 3 s, duration_s = end of record - t_start);
  ramps: the whole aligned record.
* Cycles: harmonic: cycle k holds the samples with floor((t - t0) / T) = k, T = 1 / f,
  for k = 0 .. K-1 where K = number of whole periods in [t0, t1]; ramps: one "cycle", the
  whole window. A cycle's amplitude is (max - min) / 2 of its valid samples (half the
  peak-to-peak, i.e. about the signal's own mean); a cycle with fewer than
  ``MIN_VALID_FRACTION`` valid samples is skipped.
* ``magnitude_difference_pct`` (the paper's "average difference in magnitude") = mean
  over the cycles of |A_sim - A_meas| / A_meas * 100; overall: mean over arms.
* ``phase_lag_deg``: phase of the simulated signal behind the measured one at the
  excitation frequency, arg(C_meas) - arg(C_sim), C = sum over the valid samples of the
  K whole cycles of (x - mean(x)) exp(-i 2 pi f (t - t0)), wrapped to (-180, 180];
  positive = simulation lags. NaN for ramps. Overall: circular mean over arms.
* ``left_right_asymmetry_pct`` = mean over the stations of |A_L - A_R| / mean(A_L, A_R)
  * 100 with A the arm's mean cycle amplitude, of the measurement and of the model.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

from nposts_sim.errors import InputError

__all__ = [
    'ARM_LABELS', 'METRIC_KEYS', 'MIN_VALID_FRACTION', 'Aligned', 'align', 'steady_window',
    'rms_error_deg', 'peak_error_deg', 'correlation', 'cycle_amplitudes',
    'magnitude_difference_pct', 'phase_lag_deg', 'left_right_asymmetry_pct',
    'compare_arms', 'compute_report', 'RunningStats', 'wrap_deg', 'comparison_unit', 'metric_keys',
    'UNITS',
]



def _layout(layout=None):
    if layout is None:
        from nposts_sim.rig.layout import rig_layout
        layout = rig_layout()
    comparison_unit(layout)
    return layout


UNITS = {'deg': 180.0 / math.pi, 'mm': 1e3}     # display unit per SI unit (rad, m)


def comparison_unit(layout) -> str:
    """The unit of the layout's comparison: 'deg' (trailing arms: angles in rad, shown in
    deg) or 'mm' (struts: travel in m, shown in mm). A vehicle mixing both is refused (one
    overall figure cannot pool degrees and millimetres)."""
    strut = layout.is_strut
    if strut.all():
        return 'mm'
    if strut.any():
        names = [p for p, s in zip(layout.post_order, strut) if s]
        raise InputError(f"the comparison needs one kind of station: stations {', '.join(names)} "
                         "are struts (travel, mm), the others trailing arms (angle, deg)")
    return 'deg'


def metric_keys(unit: str = 'deg') -> tuple:
    """The report's metric keys in ``unit`` ('deg' | 'mm'): the errors carry the unit, the
    phase lag is an angle (deg) for either, magnitude and correlation are ratios."""
    return tuple(k.replace('_deg', '_' + unit) if k in _LENGTHS else k for k in METRIC_KEYS)


def arm_labels() -> tuple:
    """The arms' labels (L1, ..): the rig layout's post order."""
    return _layout().post_order


def __getattr__(name: str):
    """ARM_LABELS: arm_labels(), the rig layout's, when read."""
    if name == 'ARM_LABELS':
        return arm_labels()
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
METRIC_KEYS = ('rms_error_deg', 'offset_deg', 'dynamic_rms_error_deg', 'peak_error_deg',
               'magnitude_difference_pct', 'phase_lag_deg', 'correlation')   # trailing arms
_LENGTHS = METRIC_KEYS[:4]          # in the station's unit (deg of arm angle, mm of travel)
MIN_VALID_FRACTION = 0.9   # a cycle needs this fraction of valid samples to count
AMP_EPS = 1e-12            # rad; a measured cycle amplitude below this is "no motion"
DEG = 180.0 / math.pi
_KINDS = ('harmonic', 'ramp')


# --------------------------------------------------------------------------- helpers
def _2d(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise InputError(f'{name} must be 1-D or 2-D (n, arms), got shape {a.shape}')
    return a


def _out(v: np.ndarray, one_d: bool):
    return float(v[0]) if one_d else v


def wrap_deg(x):
    """Wrap degrees to (-180, 180]."""
    w = np.mod(np.asarray(x, dtype=np.float64) + 180.0, 360.0) - 180.0
    w = np.where(w == -180.0, 180.0, w)
    return float(w) if np.ndim(w) == 0 else w


def _check_time(t, name: str) -> np.ndarray:
    t = np.asarray(t, dtype=np.float64).ravel()
    if t.size < 2:
        raise InputError(f'{name} needs at least 2 samples, got {t.size}')
    if not np.all(np.isfinite(t)):
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise InputError(f'{name}[{i}] is not finite')
    d = np.diff(t)
    if np.any(d <= 0):
        i = int(np.flatnonzero(d <= 0)[0]) + 1
        raise InputError(f'{name} must increase strictly: {name}[{i}] = {t[i]!r} after '
                         f'{t[i - 1]!r} (sort / de-duplicate first; read_rig_bag does)')
    return t


# --------------------------------------------------------------------------- alignment
class Aligned(NamedTuple):
    t: np.ndarray          # (n,) common time base: t_a's samples inside the overlap
    a: np.ndarray          # (n, k) a on t (its own samples, not interpolated)
    b: np.ndarray          # (n, k) b linearly interpolated onto t
    valid: np.ndarray      # (n, k) both finite
    nan_a: np.ndarray      # (k,) NaN source samples of a inside the overlap
    nan_b: np.ndarray      # (k,) NaN source samples of b inside the overlap
    masked: np.ndarray     # (k,) samples of t masked (a or b NaN, incl. interpolation
                           #      intervals that touch a NaN sample of b)


def align(t_a, a, t_b, b) -> Aligned:
    """Resample ``b`` onto ``t_a`` on the overlap of both time ranges (linear).

    ``a``, ``b``: (n, k) or (n,). Times must increase strictly. NaN samples stay NaN
    (an interpolated value next to a NaN sample of ``b`` is NaN too) and are counted.
    """
    t_a = _check_time(t_a, 't_a')
    t_b = _check_time(t_b, 't_b')
    A, B = _2d(a, 'a'), _2d(b, 'b')
    if A.shape[0] != t_a.size or B.shape[0] != t_b.size:
        raise InputError(f'sample counts differ from time bases: a {A.shape} vs t_a '
                         f'{t_a.size}, b {B.shape} vs t_b {t_b.size}')
    if A.shape[1] != B.shape[1]:
        raise InputError(f'a has {A.shape[1]} columns, b has {B.shape[1]}')
    lo, hi = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    sel = (t_a >= lo) & (t_a <= hi)
    if hi <= lo or sel.sum() < 2:
        raise InputError(f'the records do not overlap in time: a covers [{t_a[0]:.6g}, '
                         f'{t_a[-1]:.6g}] s, b covers [{t_b[0]:.6g}, {t_b[-1]:.6g}] s')
    t = t_a[sel]
    Aa = A[sel]
    Bb = np.empty_like(Aa)
    for j in range(B.shape[1]):
        Bb[:, j] = np.interp(t, t_b, B[:, j])
    inb = (t_b >= lo) & (t_b <= hi)
    valid = np.isfinite(Aa) & np.isfinite(Bb)
    return Aligned(t, Aa, Bb, valid, np.sum(~np.isfinite(Aa), axis=0),
                   np.sum(~np.isfinite(B[inb]), axis=0), np.sum(~valid, axis=0))


# --------------------------------------------------------------------------- simple metrics
def _err(measured, simulated):
    M, S = _2d(measured, 'measured'), _2d(simulated, 'simulated')
    if M.shape != S.shape:
        raise InputError(f'measured {M.shape} and simulated {S.shape} differ in shape')
    valid = np.isfinite(M) & np.isfinite(S)
    return M, S, valid, np.ndim(measured) == 1


def rms_error_deg(measured, simulated, scale=DEG):
    """RMS of (sim - meas) in deg per column (scalar for 1-D input); NaN samples masked.
    ``scale``: display unit per SI unit (UNITS: 1e3 gives mm of a strut's travel in m)."""
    M, S, v, one = _err(measured, simulated)
    e2 = np.where(v, (S - M) ** 2, 0.0)
    n = v.sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        r = np.sqrt(e2.sum(axis=0) / n) * scale
    return _out(np.where(n > 0, r, np.nan), one)


def peak_error_deg(measured, simulated, scale=DEG):
    """max |sim - meas| in deg per column; NaN samples masked; ``scale`` as rms_error_deg."""
    M, S, v, one = _err(measured, simulated)
    e = np.where(v, np.abs(S - M), -np.inf).max(axis=0) * scale
    return _out(np.where(v.any(axis=0), e, np.nan), one)


def correlation(measured, simulated):
    """Pearson r per column over jointly valid samples (NaN if a signal is constant)."""
    M, S, v, one = _err(measured, simulated)
    out = np.full(M.shape[1], np.nan)
    for j in range(M.shape[1]):
        x, y = M[v[:, j], j], S[v[:, j], j]
        if x.size < 2:
            continue
        dx, dy = x - x.mean(), y - y.mean()
        den = math.sqrt(float(np.dot(dx, dx)) * float(np.dot(dy, dy)))
        if den > 0:
            out[j] = float(np.dot(dx, dy)) / den
    return _out(out, one)


# --------------------------------------------------------------------------- windows, cycles
def steady_window(t, kind: str = 'harmonic', *, t_start: float = 0.0,
                  duration_s: float | None = None, ramp_s: float = 3.0) -> tuple[float, float]:
    """Steady-state window [t0, t1] (s); see the module docstring."""
    t = np.asarray(t, dtype=np.float64).ravel()
    if kind not in _KINDS:
        raise InputError(f"kind must be 'harmonic' or 'ramp', not {kind!r}")
    if kind == 'ramp':
        return float(t[0]), float(t[-1])
    end = float(t[-1]) if duration_s is None else float(t_start) + float(duration_s)
    t0 = max(float(t_start) + float(ramp_s), float(t[0]))
    t1 = min(end - float(ramp_s), float(t[-1]))
    if not t1 > t0:
        raise InputError(f'no steady-state window: record [{t[0]:.6g}, {t[-1]:.6g}] s, '
                         f't_start {t_start}, duration {duration_s}, ramps {ramp_s} s')
    return t0, t1


def _n_cycles(t0: float, t1: float, period: float | None) -> int:
    if period is None:
        return 1
    return int(math.floor((t1 - t0) / period + 1e-9))


def _cycle_of(t, t0: float, t1: float, period: float | None, K: int):
    """Cycle index of each sample (-1 outside the K whole cycles)."""
    t = np.asarray(t, dtype=np.float64)
    if period is None:
        return np.where((t >= t0) & (t <= t1), 0, -1)
    k = np.floor((t - t0) / period)
    return np.where((k >= 0) & (k < K), k, -1).astype(np.int64)


class _CycleAcc(NamedTuple):
    """Per-cycle, per-column accumulators (shared by the offline and the online code)."""
    n_total: np.ndarray    # (K,) samples in the cycle
    n_valid: np.ndarray    # (K, k)
    mn_m: np.ndarray       # (K, k) min / max of the valid measured / simulated samples
    mx_m: np.ndarray
    mn_s: np.ndarray
    mx_s: np.ndarray
    sx_m: np.ndarray       # (K, k) sum of x
    sx_s: np.ndarray
    se: np.ndarray         # (K, k) complex: sum of exp(-i w (t - t0)) over valid samples
    sxe_m: np.ndarray      # (K, k) complex: sum of x exp(-i w (t - t0))
    sxe_s: np.ndarray


def _cycle_acc(t, M, S, V, t0, t1, period) -> _CycleAcc:
    K = _n_cycles(t0, t1, period)
    k = _cycle_of(t, t0, t1, period, K)
    ncol = M.shape[1]
    w = 0.0 if period is None else 2.0 * math.pi / period
    acc = _empty_acc(max(K, 0), ncol)
    for c in range(max(K, 0)):
        rows = k == c
        acc.n_total[c] = rows.sum()
        if not rows.any():
            continue
        e = np.exp(-1j * w * (t[rows] - t0))
        for j in range(ncol):
            vv = V[rows, j]
            if not vv.any():
                continue
            xm, xs, ee = M[rows, j][vv], S[rows, j][vv], e[vv]
            acc.n_valid[c, j] = vv.sum()
            acc.mn_m[c, j], acc.mx_m[c, j] = xm.min(), xm.max()
            acc.mn_s[c, j], acc.mx_s[c, j] = xs.min(), xs.max()
            acc.sx_m[c, j], acc.sx_s[c, j] = xm.sum(), xs.sum()
            acc.se[c, j] = ee.sum()
            acc.sxe_m[c, j] = (xm * ee).sum()
            acc.sxe_s[c, j] = (xs * ee).sum()
    return acc


def _empty_acc(K: int, ncol: int) -> _CycleAcc:
    f = lambda v: np.full((K, ncol), v)  # noqa: E731
    return _CycleAcc(np.zeros(K, dtype=np.int64), np.zeros((K, ncol), dtype=np.int64),
                     f(np.inf), f(-np.inf), f(np.inf), f(-np.inf), f(0.0), f(0.0),
                     np.zeros((K, ncol), complex), np.zeros((K, ncol), complex),
                     np.zeros((K, ncol), complex))


def _amplitudes(acc: _CycleAcc) -> tuple[np.ndarray, np.ndarray]:
    """(K, k) cycle amplitudes of measured and simulated; NaN for skipped cycles."""
    ok = (acc.n_valid >= 2) & (acc.n_valid >= MIN_VALID_FRACTION * acc.n_total[:, None])
    with np.errstate(invalid='ignore'):
        am = np.where(ok, (acc.mx_m - acc.mn_m) / 2.0, np.nan)
        as_ = np.where(ok, (acc.mx_s - acc.mn_s) / 2.0, np.nan)
    return am, as_


def _magnitude_pct(am: np.ndarray, as_: np.ndarray) -> np.ndarray:
    use = np.isfinite(am) & np.isfinite(as_) & (am > AMP_EPS)
    with np.errstate(invalid='ignore', divide='ignore'):
        d = np.where(use, np.abs(as_ - am) / np.where(use, am, 1.0) * 100.0, 0.0)
        return np.where(use.any(axis=0), d.sum(axis=0) / use.sum(axis=0), np.nan)


def _phase_deg(acc: _CycleAcc) -> np.ndarray:
    n = acc.n_valid.sum(axis=0)
    se = acc.se.sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        cm = acc.sxe_m.sum(axis=0) - acc.sx_m.sum(axis=0) / n * se
        cs = acc.sxe_s.sum(axis=0) - acc.sx_s.sum(axis=0) / n * se
    ph = wrap_deg(np.degrees(np.angle(cm) - np.angle(cs)))
    bad = (n < 2) | (np.abs(cm) == 0) | (np.abs(cs) == 0) | ~np.isfinite(ph)
    return np.where(bad, np.nan, ph)


def _mean_amp(a: np.ndarray) -> np.ndarray:
    ok = np.isfinite(a)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(ok.any(axis=0), np.where(ok, a, 0.0).sum(axis=0) / ok.sum(axis=0),
                        np.nan)


def _lr_asym(mean_amp: np.ndarray, lay) -> float:
    if mean_amp.size != lay.n_posts:
        return float('nan')
    L, R = mean_amp[lay.side_posts(0)], mean_amp[lay.side_posts(1)]
    with np.errstate(invalid='ignore', divide='ignore'):
        s = np.abs(L - R) / ((L + R) / 2.0) * 100.0
    s = s[np.isfinite(s)]
    return float(s.mean()) if s.size else float('nan')


def _prep(t, measured, simulated, window, frequency_hz, kind):
    t = _check_time(t, 't')
    M, S, V, one = _err(measured, simulated)
    if M.shape[0] != t.size:
        raise InputError(f't has {t.size} samples, the signals {M.shape[0]}')
    if window is None:
        window = steady_window(t, kind)
    t0, t1 = float(window[0]), float(window[1])
    period = None
    if kind == 'harmonic':
        if frequency_hz is None or not frequency_hz > 0:
            raise InputError(f'a harmonic comparison needs frequency_hz > 0, got {frequency_hz!r}')
        period = 1.0 / float(frequency_hz)
    return t, M, S, V, one, t0, t1, period


def cycle_amplitudes(t, x, window, frequency_hz=None):
    """(K, k) half peak-to-peak per cycle of ``x`` (rad) in ``window`` (NaN if skipped).

    ``frequency_hz=None`` treats the whole window as one cycle (ramps).
    """
    kind = 'ramp' if frequency_hz is None else 'harmonic'
    t, M, _, V, one, t0, t1, period = _prep(t, x, x, window, frequency_hz, kind)
    am, _ = _amplitudes(_cycle_acc(t, M, M, V, t0, t1, period))
    return am[:, 0] if one else am


def magnitude_difference_pct(t, measured, simulated, frequency_hz=None, window=None):
    """Mean over steady-state cycles of |A_sim - A_meas| / A_meas * 100 per column.

    ``frequency_hz=None`` = ramp (one cycle over ``window``, default the whole record).
    ``window`` defaults to :func:`steady_window` with its defaults.
    """
    kind = 'ramp' if frequency_hz is None else 'harmonic'
    t, M, S, V, one, t0, t1, period = _prep(t, measured, simulated, window, frequency_hz, kind)
    am, as_ = _amplitudes(_cycle_acc(t, M, S, V, t0, t1, period))
    return _out(_magnitude_pct(am, as_), one)


def phase_lag_deg(t, measured, simulated, frequency_hz, window=None):
    """Phase of sim behind meas at ``frequency_hz`` over the whole cycles of ``window``."""
    t, M, S, V, one, t0, t1, period = _prep(t, measured, simulated, window, frequency_hz,
                                             'harmonic')
    return _out(_phase_deg(_cycle_acc(t, M, S, V, t0, t1, period)), one)


def left_right_asymmetry_pct(amplitudes, layout=None) -> float:
    """Mean over stations of |A_L - A_R| / mean(A_L, A_R) * 100; ``amplitudes`` (n_posts,) of
    ``layout`` (default the default rig's)."""
    a = np.asarray(amplitudes, dtype=np.float64).ravel()
    lay = _layout(layout)
    if a.size != lay.n_posts:
        raise InputError(f'left_right_asymmetry_pct needs {lay.n_posts} amplitudes '
                         f'({lay.span()}), got {a.size}')
    return _lr_asym(a, lay)


# --------------------------------------------------------------------------- the report dict
def _metric_dict(rms, off, peak, mag, ph, r, unit) -> dict:
    dyn = math.sqrt(max(float(rms) ** 2 - float(off) ** 2, 0.0)) if math.isfinite(rms) else float('nan')
    return dict(zip(metric_keys(unit), (float(rms), float(off), dyn, float(peak), float(mag),
                                        float(ph), float(r))))


def _finite_mean(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else float('nan')


def _assemble(lay, labels, rms, off, e2_sum, n_valid, peak, mag, ph, r, am_mean, as_mean, info, notes):
    """`off`: per-arm mean error (display unit), NaN for an arm without valid samples;
    `e2_sum`, `am_mean`, `as_mean` SI (rad, m)."""
    unit = comparison_unit(lay)
    sc = UNITS[unit]
    arms = {lab: _metric_dict(rms[j], off[j], peak[j], mag[j], ph[j], r[j], unit)
            for j, lab in enumerate(labels)}
    ntot = int(np.sum(n_valid))
    overall_rms = math.sqrt(float(np.sum(e2_sum)) / ntot) * sc if ntot else float('nan')
    overall_off = (math.sqrt(float(np.sum(np.where(n_valid > 0, np.nan_to_num(off) ** 2 * n_valid, 0.0)))
                             / ntot) if ntot else float('nan'))
    pk = peak[np.isfinite(peak)]
    php = ph[np.isfinite(ph)]
    overall_ph = (wrap_deg(math.degrees(np.angle(np.exp(1j * np.radians(php)).sum())))
                  if php.size else float('nan'))
    overall = _metric_dict(overall_rms, overall_off, pk.max() if pk.size else float('nan'),
                           _finite_mean(mag), overall_ph, _finite_mean(r), unit)
    if np.all(np.isnan(ph)) and info.get('kind') == 'ramp':
        notes.append('phase_lag_deg is NaN: not defined for ramp excitation')
    info['unit'] = unit
    info[f'mean_amplitude_{unit}'] = {
        'measured': {lab: float(am_mean[j] * sc) for j, lab in enumerate(labels)},
        'model': {lab: float(as_mean[j] * sc) for j, lab in enumerate(labels)}}
    return {'overall': overall, 'arms': arms,
            'left_right_asymmetry_pct': {'measured': _lr_asym(am_mean, lay),
                                         'model': _lr_asym(as_mean, lay)},
            'analysis': info, 'notes': notes}


def compute_report(t, measured, simulated, *, kind: str = 'harmonic',
                   frequency_hz: float | None = None, t_start: float = 0.0,
                   duration_s: float | None = None, ramp_s: float = 3.0,
                   labels: Sequence[str] | None = None, layout=None) -> dict:
    """Every metric on already aligned data: ``t`` (n,), ``measured``/``simulated`` (n, n_posts)
    rad; ``labels`` default: the post order of ``layout`` (default the default rig's).

    Returns ``{'overall': {metric: value}, 'arms': {'L1': {...}, ..., 'R6': {...}},
    'left_right_asymmetry_pct': {'measured': x, 'model': y}, 'analysis': {...},
    'notes': [...]}`` with metric keys :data:`METRIC_KEYS`; NaN where not computable.
    """
    if kind not in _KINDS:
        raise InputError(f"kind must be 'harmonic' or 'ramp', not {kind!r}")
    lay = _layout(layout)
    sc = UNITS[comparison_unit(lay)]
    labels = lay.post_order if labels is None else labels
    t = _check_time(t, 't')
    M, S, V, _ = _err(measured, simulated)
    if M.shape[1] != len(labels):
        raise InputError(f'{M.shape[1]} arms but {len(labels)} labels')
    window = steady_window(t, kind, t_start=t_start, duration_s=duration_s, ramp_s=ramp_s)
    t, M, S, V, _, t0, t1, period = _prep(t, M, S, window, frequency_hz, kind)
    notes: list[str] = []
    e2 = np.where(V, (S - M) ** 2, 0.0).sum(axis=0)
    n = V.sum(axis=0)
    acc = _cycle_acc(t, M, S, V, t0, t1, period)
    am, as_ = _amplitudes(acc)
    mag = _magnitude_pct(am, as_)
    ph = _phase_deg(acc) if kind == 'harmonic' else np.full(M.shape[1], np.nan)
    K = am.shape[0]
    if K == 0:
        notes.append(f'no whole excitation period in the steady window [{t0:.6g}, {t1:.6g}] s')
    skipped = int(np.sum(~np.isfinite(am)))
    if skipped and K:
        notes.append(f'{skipped} arm-cycle(s) skipped: fewer than '
                     f'{MIN_VALID_FRACTION:.0%} valid samples')
    masked = (~V).sum(axis=0)
    if masked.any():
        notes.append('NaN samples masked: ' + ', '.join(
            f'{labels[j]}: {int(masked[j])}' for j in np.flatnonzero(masked)))
    info = {'kind': kind, 'frequency_hz': None if frequency_hz is None else float(frequency_hz),
            'window_s': [t0, t1], 'n_cycles': int(K), 'n_samples': int(t.size),
            'masked_samples': {labels[j]: int(masked[j]) for j in range(len(labels))}}
    with np.errstate(invalid='ignore', divide='ignore'):
        off = np.where(n > 0, np.where(V, S - M, 0.0).sum(axis=0) / np.maximum(n, 1) * sc, np.nan)
    return _assemble(lay, labels, rms_error_deg(M, S, sc), off, e2, n, peak_error_deg(M, S, sc), mag, ph,
                     correlation(M, S), _mean_amp(am), _mean_amp(as_), info, notes)


def compare_arms(t_meas, measured, t_sim, simulated, **kw) -> dict:
    """Align (sim onto the measurement's time base, on the overlap) then :func:`compute_report`.

    Keyword arguments are those of :func:`compute_report`; the alignment's NaN counts go to
    ``analysis``.
    """
    al = align(t_meas, measured, t_sim, simulated)
    rep = compute_report(al.t, al.a, al.b, **kw)
    labels = kw.get('labels') or _layout(kw.get('layout')).post_order
    rep['analysis']['nan_source_samples'] = {
        'measured': {labels[j]: int(al.nan_a[j]) for j in range(len(labels))},
        'simulated': {labels[j]: int(al.nan_b[j]) for j in range(len(labels))}}
    rep['analysis']['overlap_s'] = [float(al.t[0]), float(al.t[-1])]
    return rep


# --------------------------------------------------------------------------- online
class RunningStats:
    """Incremental per-arm comparison for the comparator node (sample by sample).

    ``update(t, measured, simulated)`` with (n_arms,) rad arrays (NaN entries are skipped for
    that arm). RMS and peak from running sums; Pearson r from Welford's running means and
    co-moments (numerically stable running sums). With ``frequency_hz`` (harmonic; needs
    ``duration_s``) or ``kind='ramp'`` it also keeps the per-cycle amplitudes and Fourier
    sums of the steady-state window, so ``snapshot()`` gives magnitude difference, phase
    lag and left/right asymmetry too; a harmonic cycle counts once a sample past its end
    has arrived. After the whole record has been fed, ``snapshot()`` equals
    :func:`compute_report` on the same samples (up to summation rounding).
    """

    def __init__(self, n_arms: int | None = None, *, kind: str = 'harmonic',
                 frequency_hz: float | None = None, t_start: float = 0.0,
                 duration_s: float | None = None, ramp_s: float = 3.0,
                 labels: Sequence[str] | None = None, layout=None) -> None:
        """``n_arms``, ``labels``: default those of ``layout`` (default the default rig's)."""
        self.layout = _layout(layout)
        self.scale = UNITS[comparison_unit(self.layout)]     # display unit per SI unit
        labels = self.layout.post_order if labels is None else labels
        n_arms = len(labels) if n_arms is None else n_arms
        if kind not in _KINDS:
            raise InputError(f"kind must be 'harmonic' or 'ramp', not {kind!r}")
        if len(labels) != n_arms:
            raise InputError(f'{n_arms} arms but {len(labels)} labels')
        self.kind, self.labels, k = kind, tuple(labels), n_arms
        self.frequency_hz = frequency_hz
        self.n = np.zeros(k, dtype=np.int64)
        self.e2 = np.zeros(k)
        self.peak = np.full(k, -np.inf)
        self.mean_m = np.zeros(k)
        self.mean_s = np.zeros(k)
        self.m2_m = np.zeros(k)
        self.m2_s = np.zeros(k)
        self.c_ms = np.zeros(k)
        self.samples = 0
        self.t_last = -math.inf
        self._cycles = False
        self.period = None
        if kind == 'harmonic' and frequency_hz and duration_s is not None:
            self._cycles = True
            self.period = 1.0 / float(frequency_hz)
            self.t0 = float(t_start) + float(ramp_s)
            self.t1 = float(t_start) + float(duration_s) - float(ramp_s)
            self.K = _n_cycles(self.t0, self.t1, self.period)
            self.w = 2.0 * math.pi / self.period
        elif kind == 'ramp':
            self._cycles = True
            self.t0 = None  # first sample
            self.K = 1
            self.w = 0.0
        self._closed = _empty_acc(0, k)
        self._cur_k = -1
        self._cur = _empty_acc(1, k)

    def update(self, t: float, measured, simulated) -> None:
        x = np.asarray(measured, dtype=np.float64).ravel()
        y = np.asarray(simulated, dtype=np.float64).ravel()
        if x.size != self.n.size or y.size != self.n.size:
            raise InputError(f'RunningStats.update needs {self.n.size} values, got '
                             f'{x.size} and {y.size}')
        t = float(t)
        if not t > self.t_last:
            raise InputError(f'RunningStats.update: time {t!r} does not increase '
                             f'(last {self.t_last!r})')
        self.t_last = t
        self.samples += 1
        v = np.isfinite(x) & np.isfinite(y)
        if v.any():
            xv, yv = np.where(v, x, 0.0), np.where(v, y, 0.0)
            e = np.where(v, yv - xv, 0.0)
            self.e2 += e * e
            self.peak = np.where(v, np.maximum(self.peak, np.abs(e)), self.peak)
            n = self.n + v
            nn = np.where(n > 0, n, 1)
            dx = np.where(v, xv - self.mean_m, 0.0)
            dy = np.where(v, yv - self.mean_s, 0.0)
            self.mean_m = self.mean_m + dx / nn
            self.mean_s = self.mean_s + dy / nn
            self.m2_m += np.where(v, dx * (xv - self.mean_m), 0.0)
            self.m2_s += np.where(v, dy * (yv - self.mean_s), 0.0)
            self.c_ms += np.where(v, dx * (yv - self.mean_s), 0.0)
            self.n = n
        if self._cycles:
            self._update_cycles(t, x, y, v)

    def _update_cycles(self, t, x, y, v) -> None:
        if self.kind == 'ramp':
            if self.t0 is None:
                self.t0 = t
            k = 0
        else:
            k = int(_cycle_of(np.array([t]), self.t0, self.t1, self.period, self.K)[0])
            raw = math.floor((t - self.t0) / self.period)
            if self._cur_k >= 0 and raw > self._cur_k:
                self._close_current()
            if k < 0:
                return
        if self._cur_k != k:
            self._cur_k = k
            self._cur = _empty_acc(1, self.n.size)
        c = self._cur
        c.n_total[0] += 1
        e = np.exp(-1j * self.w * (t - self.t0))
        c.n_valid[0] += v
        c.mn_m[0] = np.where(v, np.minimum(c.mn_m[0], x), c.mn_m[0])
        c.mx_m[0] = np.where(v, np.maximum(c.mx_m[0], x), c.mx_m[0])
        c.mn_s[0] = np.where(v, np.minimum(c.mn_s[0], y), c.mn_s[0])
        c.mx_s[0] = np.where(v, np.maximum(c.mx_s[0], y), c.mx_s[0])
        c.sx_m[0] += np.where(v, x, 0.0)
        c.sx_s[0] += np.where(v, y, 0.0)
        c.se[0] += np.where(v, e, 0.0)
        c.sxe_m[0] += np.where(v, x * e, 0.0)
        c.sxe_s[0] += np.where(v, y * e, 0.0)

    def _close_current(self) -> None:
        self._closed = _CycleAcc(*(np.concatenate([a, b]) for a, b in zip(self._closed, self._cur)))
        self._cur_k = -1
        self._cur = _empty_acc(1, self.n.size)

    def snapshot(self) -> dict:
        """Same structure and keys as :func:`compute_report` (NaN where not computable)."""
        k = self.n.size
        notes: list[str] = []
        with np.errstate(invalid='ignore', divide='ignore'):
            rms = np.where(self.n > 0, np.sqrt(self.e2 / self.n) * self.scale, np.nan)
            den = np.sqrt(self.m2_m * self.m2_s)
            r = np.where((self.n >= 2) & (den > 0), self.c_ms / den, np.nan)
        peak = np.where(self.n > 0, self.peak * self.scale, np.nan)
        off = np.where(self.n > 0, (self.mean_s - self.mean_m) * self.scale, np.nan)
        mag = np.full(k, np.nan)
        ph = np.full(k, np.nan)
        am_mean = as_mean = np.full(k, np.nan)
        n_cycles = 0
        if self._cycles:
            acc = self._closed
            if self.kind == 'ramp' and self._cur_k == 0:
                acc = self._cur
            n_cycles = acc.n_total.size
            if n_cycles:
                am, as_ = _amplitudes(acc)
                mag = _magnitude_pct(am, as_)
                am_mean, as_mean = _mean_amp(am), _mean_amp(as_)
                if self.kind == 'harmonic':
                    ph = _phase_deg(acc)
        else:
            notes.append('magnitude_difference_pct, phase_lag_deg and asymmetry need '
                         'frequency_hz and duration_s (harmonic) or kind="ramp"')
        info = {'kind': self.kind, 'frequency_hz': self.frequency_hz,
                'window_s': ([self.t0, self.t1] if self._cycles and self.kind == 'harmonic'
                             else None),
                'n_cycles': int(n_cycles), 'n_samples': int(self.samples),
                'masked_samples': {lab: int(self.samples - self.n[j])
                                   for j, lab in enumerate(self.labels)}}
        return _assemble(self.layout, self.labels, rms, off, self.e2, self.n, peak, mag, ph, r, am_mean,
                         as_mean, info, notes)
