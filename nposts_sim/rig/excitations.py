"""Post excitations of the test matrix (the paper's Table 1) and CSV-defined motions.

Every motion is analytic: :func:`post_motion` returns the displacement of each of the
posts from mid-stroke (m, positive up) and its exact first and second time derivatives,
shape ``(len(t), n_posts)`` in the rig's post order (rig/layout.py: ``L1..Ln R1..Rn``).

Kinds
-----
``shake``       every post ``z = e(t) A sin(2 pi f t)``
``pitch``       post i: ``g_i e(t) A sin(2 pi f t)`` with ``g_i = (x_i - x_mid)/(x_front - x_mid)``
                (x = pan centre, x_mid midway between the front and rear pan centres of that
                side), so front = +1, rear = -1 and the line through the front and rear pan
                centres passes through every other pan centre at every instant.
``roll``        post i: ``s_i e(t) A sin(2 pi f t)``, ``s_i`` = +1 left, -1 right (any N)
``warp``        post i: ``s_i g_i e(t) A sin(2 pi f t)``: the pitch gain times the side sign, so
                left-front and right-rear +A, right-front and left-rear -A; on more than two
                stations per side the middle posts lie on the two straight lines through the
                front and rear pans (a twist linear in x). Antisymmetric left/right and (for
                stations symmetric about x_mid) front/rear; zero mean, no heave, no pitch
                moment; orthogonal to shake, pitch and roll when the stations are symmetric.
``ramp_shake``  every post ``A p(t)``, ``p`` = 0 -> 1 -> 0 (see below)
``ramp_pitch``  ``g_i A p(t)`` (front up, rear down)
``csv``         read from a CSV file by :class:`CsvMotion`
``road``        a random ISO 8608 road driven at a speed, ``bump`` a single 1-cos bump or
                pothole: rig/road_input.py (each station meets the road at its own time)

Run names: Table 1's (``config/matrix.yaml``, :func:`run_by_name`) and, for any layout,
generated ones (:func:`named_run`): ``roll_40mm_1.0hz``, ``warp_40mm_1.0hz`` (the harmonic
defaults of the matrix: 15 s, 3 s envelope ramp) and the road names of rig/road_input.py.

Harmonic envelope ``e(t)``: linear 0 -> 1 over ``[0, env_ramp_s]``, 1, linear 1 -> 0 over
``[duration_s - env_ramp_s, duration_s]``, 0 outside ``[0, duration_s]``. Derivatives are
the exact derivatives of the product, including ``e'``; ``e''`` is zero away from the four
kinks. Note: at ``t = env_ramp_s`` and ``t = duration_s - env_ramp_s`` the product's
velocity jumps by ``A |sin(2 pi f t)| / env_ramp_s`` (at most A/3 s^-1, 23 mm/s at 70 mm) -
this is the paper's linear ramp taken literally; at ``t = 0`` and, for every Table 1
frequency, at ``t = 15 s`` the sine is zero so the motion starts and ends at rest.

Ramp profile ``p(t)``: zero during a lead-in of ``lead_s`` (0.5 s), up with the quintic
smoothstep ``S(s) = 10 s^3 - 15 s^4 + 6 s^5`` over ``rise_s`` (0.2 s; C2: zero velocity and
acceleration at both ends, peak velocity 1.875 A / rise_s, peak acceleration
5.7735 A / rise_s^2), dwell ``dwell_s`` (5 s), down with ``1 - S`` over ``rise_s``, then zero
for a tail of ``tail_s`` (3 s) so that the response settles. Total
``duration_s = lead_s + 2 rise_s + dwell_s + tail_s`` (8.9 s). lead/tail are our choice.
"""
from __future__ import annotations

import difflib
import functools
import math
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from nposts_sim.errors import InputError
from nposts_sim.paths import config_file, load_yaml

from .layout import RigLayout, rig_layout

HARMONIC_KINDS = ("shake", "pitch", "roll", "warp")
RAMP_KINDS = ("ramp_shake", "ramp_pitch")
ROAD_KINDS = ("road", "bump")           # rig/road_input.py
KINDS = HARMONIC_KINDS + RAMP_KINDS + ("csv",) + ROAD_KINDS


# --------------------------------------------------------------------------- helpers
def _get(d, key, where, kind=None):
    if not isinstance(d, dict) or key not in d:
        raise InputError(f"{where}: missing key '{key}'")
    v = d[key]
    if kind == "number":
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{where}.{key}: expected a finite number, got {v!r}")
        return float(v)
    if kind == "positive":
        v = _get(d, key, where, "number")
        if v <= 0:
            raise InputError(f"{where}.{key}: must be > 0, got {v!r}")
        return v
    return v


def _num_list(v, n, where):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise InputError(f"{where}: expected a list of {n} numbers, got {v!r}")
    out = []
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(f"{where}[{i}]: expected a finite number, got {x!r}")
        out.append(float(x))
    return out


# --------------------------------------------------------------------------- run specs
class RunSpec(NamedTuple):
    """One excitation. Times in s, amplitude in m (front post for pitch kinds)."""
    name: str
    kind: str                   # one of KINDS
    amplitude_m: float = 0.0
    freq_hz: float = 0.0        # harmonic only (0 otherwise)
    duration_s: float = 0.0     # total length of the run, t in [0, duration_s]
    rise_s: float = 0.0         # ramp only: rise (and fall) time
    dwell_s: float = 0.0        # ramp only: time at the top between rise and fall
    env_ramp_s: float = 0.0     # harmonic only: linear amplitude ramp at start and end
    lead_s: float = 0.0         # ramp only: zero command before the rise
    tail_s: float = 0.0         # ramp only: zero command after the fall
    csv_path: str = ""          # csv only
    csv_units: str = ""         # csv only: 'm' | 'mm' for bare post column names ('' = from header / m)
    # road kinds only (rig/road_input.py); amplitude_m = bump height (negative: pothole),
    # env_ramp_s = the road's fade-in/out time, lead_s/tail_s = flat road before / after
    speed_mps: float = 0.0      # vehicle speed over the road
    length_m: float = 0.0       # road: length of the rough section; bump: bump length
    road_class: str = ""        # road: ISO 8608 class 'A'..'H'
    seed: int = 0               # road: random phases
    tracks: str = ""            # road: 'independent' | 'same' (left and right profiles)

    @property
    def is_harmonic(self) -> bool:
        return self.kind in HARMONIC_KINDS

    @property
    def is_ramp(self) -> bool:
        return self.kind in RAMP_KINDS

    @property
    def is_road(self) -> bool:
        return self.kind in ROAD_KINDS


def run_name(kind: str, amplitude_m: float, freq_hz: float = 0.0) -> str:
    """Stable run name: ``shake_70mm_1.0hz``, ``roll_40mm_0.8hz``, ``ramp_shake_90mm``."""
    mm = int(round(amplitude_m * 1000.0))
    if kind in HARMONIC_KINDS:
        return f"{kind}_{mm}mm_{freq_hz:.1f}hz"
    return f"{kind}_{mm}mm"


def harmonic_run(kind, amplitude_m, freq_hz, duration_s=15.0, env_ramp_s=3.0) -> RunSpec:
    if kind not in HARMONIC_KINDS:
        raise InputError(f"harmonic run: kind must be one of {HARMONIC_KINDS}, got {kind!r}")
    if not (freq_hz > 0 and env_ramp_s > 0 and 2 * env_ramp_s <= duration_s):
        raise InputError(f"harmonic run {kind} {amplitude_m} m {freq_hz} Hz: need freq_hz > 0 and "
                         f"0 < 2*env_ramp_s ({env_ramp_s}) <= duration_s ({duration_s})")
    return RunSpec(run_name(kind, amplitude_m, freq_hz), kind, float(amplitude_m), float(freq_hz),
                   float(duration_s), env_ramp_s=float(env_ramp_s))


def ramp_run(kind, amplitude_m, rise_s=0.2, dwell_s=5.0, lead_s=0.5, tail_s=3.0) -> RunSpec:
    if kind not in RAMP_KINDS:
        raise InputError(f"ramp run: kind must be one of {RAMP_KINDS}, got {kind!r}")
    duration = lead_s + 2.0 * rise_s + dwell_s + tail_s
    return RunSpec(run_name(kind, amplitude_m), kind, float(amplitude_m), 0.0, float(duration),
                   rise_s=float(rise_s), dwell_s=float(dwell_s), lead_s=float(lead_s),
                   tail_s=float(tail_s))


def _csv_kwargs(units, layout):
    """_csv_motion_cached's keyword tuple (hashable: the layout by its file)."""
    return ((("units", units),) if units else ()) + (
        (("layout", layout.source),) if layout is not None else ())


def csv_run(path, name=None, units=None, layout=None) -> RunSpec:
    """RunSpec for a CSV-defined motion (validates the file now, against ``layout``'s posts,
    default config/rig.yaml's). amplitude_m = max |z|."""
    m = _csv_motion_cached(str(Path(path).resolve()), _csv_kwargs(units, layout))
    return RunSpec(name or Path(path).stem, "csv", float(np.max(np.abs(m.z))), 0.0, float(m.t_end),
                   csv_path=str(Path(path).resolve()), csv_units=units or "")


def matrix_runs(path=None) -> list[RunSpec]:
    """The 38 runs of Table 1 from ``config/matrix.yaml`` (or ``path``), in file order."""
    p = Path(path) if path is not None else config_file("matrix.yaml")
    return list(_matrix_cached(str(p.resolve())))


@functools.lru_cache(maxsize=8)
def _matrix_cached(path: str) -> tuple:
    d = load_yaml(path)
    w = Path(path).name
    hd = _get(d, "harmonic_defaults", w)
    rd = _get(d, "ramp_defaults", w)
    h_dur = _get(hd, "duration_s", f"{w}: harmonic_defaults", "positive")
    h_ramp = _get(hd, "env_ramp_s", f"{w}: harmonic_defaults", "positive")
    if 2 * h_ramp > h_dur:
        raise InputError(f"{w}: harmonic_defaults: 2*env_ramp_s ({2 * h_ramp}) exceeds duration_s ({h_dur})")
    rw = f"{w}: ramp_defaults"
    rise = _get(rd, "rise_s", rw, "positive")
    dwell = _get(rd, "dwell_s", rw, "number")
    lead = _get(rd, "lead_s", rw, "number")
    tail = _get(rd, "tail_s", rw, "number")
    for k, v in (("dwell_s", dwell), ("lead_s", lead), ("tail_s", tail)):
        if v < 0:
            raise InputError(f"{rw}.{k}: must be >= 0, got {v}")
    groups = _get(d, "groups", w)
    if not isinstance(groups, list) or not groups:
        raise InputError(f"{w}: groups: expected a non-empty list")
    runs = []
    for gi, g in enumerate(groups):
        gw = f"{w}: groups[{gi}]"
        kind = _get(g, "kind", gw)
        if kind not in HARMONIC_KINDS + RAMP_KINDS:
            raise InputError(f"{gw}.kind: expected one of {HARMONIC_KINDS + RAMP_KINDS}, got {kind!r}")
        amp = _get(g, "amplitude_m", gw, "positive")
        if kind in HARMONIC_KINDS:
            freqs = _get(g, "freqs_hz", gw)
            if not isinstance(freqs, list) or not freqs:
                raise InputError(f"{gw}.freqs_hz: expected a non-empty list of frequencies (Hz)")
            for fi, f in enumerate(_num_list(freqs, len(freqs), f"{gw}.freqs_hz")):
                if f <= 0:
                    raise InputError(f"{gw}.freqs_hz[{fi}]: must be > 0, got {f}")
                runs.append(harmonic_run(kind, amp, f, h_dur, h_ramp))
        else:
            runs.append(ramp_run(kind, amp, _get(g, "rise_s", gw, "positive") if "rise_s" in g else rise,
                                 dwell, lead, tail))
    names = [r.name for r in runs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{w}: duplicate run names {dup}")
    exp = d.get("expected_runs")
    if exp is not None and exp != len(runs):
        raise InputError(f"{w}: expected_runs is {exp} but groups expand to {len(runs)} runs")
    return tuple(runs)


def run_by_name(name: str, path=None) -> RunSpec:
    """The matrix run called ``name``; InputError listing close names if unknown."""
    runs = matrix_runs(path)
    by = {r.name: r for r in runs}
    key = str(name).strip().lower()
    if key in by:
        return by[key]
    close = difflib.get_close_matches(key, list(by), n=6, cutoff=0.6)
    hint = f"close names: {', '.join(close)}" if close else f"known runs include {', '.join(list(by)[:3])}, ..."
    raise InputError(f"unknown run {name!r} ({len(by)} runs in the matrix); {hint}")


_GENERATED_HARMONIC = re.compile(r"(roll|warp)_(\d+)mm_(\d+(?:\.\d)?)hz")


def matrix_defaults(path=None) -> dict:
    """The matrix's run conventions, for generated runs: ``duration_s``/``env_ramp_s`` of its
    harmonic runs, ``lead_s``/``tail_s`` of its ramp runs (config/matrix.yaml defaults)."""
    runs = matrix_runs(path)
    h = next((r for r in runs if r.is_harmonic), None)
    r = next((r for r in runs if r.is_ramp), None)
    if h is None or r is None:
        raise InputError("generated runs take their defaults from the matrix's harmonic and ramp "
                         "runs, but the matrix has no " + ("harmonic" if h is None else "ramp") + " run")
    return {"duration_s": h.duration_s, "env_ramp_s": h.env_ramp_s, "lead_s": r.lead_s, "tail_s": r.tail_s}


def named_run(name: str, layout=None, path=None) -> RunSpec:
    """A Table 1 run (:func:`run_by_name`) or a generated one, for any layout:
    ``roll_40mm_1.0hz`` / ``warp_40mm_1.0hz`` (amplitude in whole mm, frequency to 0.1 Hz, the
    matrix's harmonic duration and envelope ramp), and the road names of rig/road_input.py
    (``road_iso_c_5mps_s1``, ``bump_50mm_1.0m_2mps``, ``pothole_...``). A generated run is
    checked against the layout's post envelope: InputError naming the post, the limit and
    the value if it exceeds it (never clamped)."""
    key = str(name).strip().lower()
    if key in {r.name for r in matrix_runs(path)}:
        return run_by_name(key, path)
    prefix = key.split("_", 1)[0]
    if prefix in ("roll", "warp"):
        m = _GENERATED_HARMONIC.fullmatch(key)
        if not m:
            raise InputError(f"run {name!r}: a {prefix} run is named {prefix}_<amplitude>mm_<frequency>hz "
                             f"(whole mm, frequency to 0.1 Hz), e.g. {prefix}_40mm_1.0hz")
        if int(m[2]) <= 0:
            raise InputError(f"run {name!r}: the amplitude must be > 0 mm")
        d = matrix_defaults(path)
        spec = harmonic_run(m[1], int(m[2]) / 1000.0, float(m[3]), d["duration_s"], d["env_ramp_s"])
    else:
        from .road_input import ROAD_PREFIXES, road_run_by_name
        if prefix not in ROAD_PREFIXES:
            try:
                return run_by_name(name, path)
            except InputError as exc:
                raise InputError(f"{exc}; or a generated run: roll_40mm_1.0hz, warp_40mm_1.0hz, "
                                 "road_iso_c_5mps_s1, bump_50mm_1.0m_2mps, pothole_50mm_1.0m_2mps "
                                 "(README: Excitations)") from None
        spec = road_run_by_name(key, layout, path)
    check_in_envelope(spec, layout)
    return spec


def check_in_envelope(spec: RunSpec, layout=None) -> None:
    """InputError if ``spec``'s motion, sampled at the layout's rate over ``[0, duration_s]``
    (and the move from rest to the first sample), exceeds the layout's post envelope; the
    message names the post, the quantity, the value and the limit."""
    lay = rig_layout() if layout is None else layout
    t = sample_times(spec, lay.sample_rate_hz)
    rep = lay.envelope.check(*post_motion(spec, t, None, lay), t=t, from_rest=1.0 / lay.sample_rate_hz,
                             names=lay.post_order)
    if not rep.ok:
        raise InputError(f"run {spec.name!r} exceeds the post envelope of {Path(lay.source).name} "
                         f"({lay.envelope.describe()}): {rep.summary()}")


def sample_times(spec: RunSpec, rate_hz: float | None = None) -> np.ndarray:
    """Sample instants ``k / rate_hz`` covering ``[0, duration_s]`` (exact k/rate values);
    default rate: the rig's (config/rig.yaml sample_rate_hz)."""
    rate_hz = rig_layout().sample_rate_hz if rate_hz is None else rate_hz
    n = int(math.floor(spec.duration_s * rate_hz + 1e-9)) + 1
    return np.arange(n) / float(rate_hz)


# --------------------------------------------------------------------------- profiles
def per_post_x(pan_x, layout=None) -> np.ndarray:
    """(n_posts,) pan centre x (m) from ``pan_x`` per post or per station (one side, front
    to rear; both sides alike); default (None): the layout's."""
    lay = rig_layout() if layout is None else layout
    x = np.asarray(lay.pan_x if pan_x is None else pan_x, dtype=float)
    if x.shape == (lay.stations_per_side,):
        x = np.concatenate([x, x])
    if x.shape != (lay.n_posts,):
        raise InputError(f"pan_x: expected shape ({lay.n_posts},) or ({lay.stations_per_side},), "
                         f"got {x.shape}")
    return x


def side_signs(layout=None) -> np.ndarray:
    """(n_posts,) +1 on the left side, -1 on the right (the roll pattern)."""
    lay = rig_layout() if layout is None else layout
    return 1.0 - 2.0 * np.asarray(lay.side, dtype=float)


def pitch_gains(pan_x, layout=None) -> np.ndarray:
    """(n_posts,) gains ``(x_i - x_mid)/(x_front - x_mid)`` per side (front +1, rear -1);
    ``pan_x`` per post or per station (one side, front to rear)."""
    lay = rig_layout() if layout is None else layout
    x = per_post_x(pan_x, lay)
    g = np.empty(lay.n_posts)
    for s in range(2):
        idx = lay.side_posts(s)
        xf, xr = x[idx[0]], x[idx[-1]]
        if not xf > xr:
            raise InputError(f"pan_x: front pan x ({xf}) must exceed rear pan x ({xr})")
        xm = 0.5 * (xf + xr)
        g[idx] = (x[idx] - xm) / (xf - xm)
    return g


def harmonic_envelope(t, duration_s, ramp_s):
    """Linear amplitude envelope e(t) and its derivative e'(t) (zero at the kinks' right side)."""
    t = np.asarray(t, dtype=float)
    e = np.clip(np.minimum(t, duration_s - t) / ramp_s, 0.0, 1.0)
    rising = (t >= 0.0) & (t < ramp_s) & (t <= duration_s - t)
    falling = (t > duration_s - ramp_s) & (t <= duration_s) & (t > duration_s - t)
    ed = (rising.astype(float) - falling.astype(float)) / ramp_s
    return e, ed


def smoothstep5(s):
    """Quintic smoothstep S(s) and dS/ds, d2S/ds2 (s clipped to [0, 1])."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    s2 = s * s
    S = s2 * s * (10.0 + s * (-15.0 + 6.0 * s))
    Sd = 30.0 * s2 * (1.0 - s) ** 2
    Sdd = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return S, Sd, Sdd


def ramp_profile(t, spec: RunSpec):
    """p(t), p'(t), p''(t) of a ramp run (0 -> 1 -> 0)."""
    t = np.asarray(t, dtype=float)
    r = spec.rise_s
    t_down = spec.lead_s + r + spec.dwell_s
    Su, Sud, Sudd = smoothstep5((t - spec.lead_s) / r)
    Sd, Sdd, Sddd = smoothstep5((t - t_down) / r)
    return Su - Sd, (Sud - Sdd) / r, (Sudd - Sddd) / (r * r)


def pattern(kind, pan_x=None, layout=None) -> np.ndarray:
    """(n_posts,) gain of each post for a harmonic or ramp kind (module doc): shake 1,
    pitch g_i, roll s_i, warp s_i g_i."""
    lay = rig_layout() if layout is None else layout
    if kind in ("pitch", "ramp_pitch"):
        return pitch_gains(lay.pan_x if pan_x is None else pan_x, lay)
    if kind == "roll":
        return side_signs(lay)
    if kind == "warp":
        return side_signs(lay) * pitch_gains(lay.pan_x if pan_x is None else pan_x, lay)
    return np.ones(lay.n_posts)


def post_motion(spec: RunSpec, t, pan_x=None, layout=None):
    """Post displacement, velocity, acceleration ``(z, zd, zdd)``, each ``(len(t), n_posts)``.

    ``pan_x``: (n_posts,) or (stations_per_side,) pan centre x (m) for the pitch and warp
    patterns and the road's delays; default from ``config/rig.yaml``. ``layout``: the rig
    (default: ``rig_layout()``). Outside ``[0, duration_s]`` the command is zero (harmonic,
    ramp, road) or held at the end values (csv).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1:
        raise InputError(f"post_motion: t must be 1-D, got shape {t.shape}")
    if spec.kind == "csv":
        kw = _csv_kwargs(spec.csv_units, layout)
        return _csv_motion_cached(str(Path(spec.csv_path).resolve()), kw)(t)
    if spec.kind not in KINDS:
        raise InputError(f"run {spec.name!r}: unknown kind {spec.kind!r}; expected one of {KINDS}")
    if spec.is_road:
        from .road_input import road_motion
        return road_motion(spec, t, pan_x, layout)
    g = spec.amplitude_m * pattern(spec.kind, pan_x, layout)
    if spec.is_harmonic:
        w = 2.0 * math.pi * spec.freq_hz
        e, ed = harmonic_envelope(t, spec.duration_s, spec.env_ramp_s)
        sn, cs = np.sin(w * t), np.cos(w * t)
        p = e * sn
        pd = ed * sn + e * w * cs
        pdd = 2.0 * ed * w * cs - e * (w * w) * sn
    else:
        p, pd, pdd = ramp_profile(t, spec)
    return np.outer(p, g), np.outer(pd, g), np.outer(pdd, g)


# --------------------------------------------------------------------------- CSV motion
_TIME_COLS = ("t", "t_s")
_UNIT_SCALE = {"m": 1.0, "mm": 1e-3}


class CsvMotion:
    """Post motion from a CSV file, interpolated and differentiated consistently.

    File: one header line, then numeric rows; blank lines and ``#`` comment lines are
    skipped. Columns (any order): time ``t`` or ``t_s`` (s, strictly increasing) and the
    rig's posts (``L1..R6`` on the reference rig: rig/layout.py). Post columns are in metres,
    or carry a unit suffix ``L1_m`` / ``L1_mm`` (all the same); ``units='mm'`` declares bare names to be mm.

    ``method='cubic'`` (default): scipy ``CubicSpline`` (``bc_type``, default
    'not-a-knot'); zd and zdd are the spline's exact derivatives (C2). ``method='linear'``:
    piecewise linear z, piecewise constant zd, zero zdd. Outside the file's time range the
    end values are held with zero velocity and acceleration.
    """

    def __init__(self, path, units=None, method="cubic", bc_type="not-a-knot", layout=None):
        """``layout``: the rig whose posts the columns are (a RigLayout or its file; default
        config/rig.yaml)."""
        from nposts_sim.io.csv_io import read_numeric_csv

        self.path = str(path)
        name = Path(path).name
        if units is not None and units not in _UNIT_SCALE:
            raise InputError(f"{name}: units must be 'm' or 'mm', got {units!r}")
        if method not in ("cubic", "linear"):
            raise InputError(f"{name}: method must be 'cubic' or 'linear', got {method!r}")
        header, data, lines = read_numeric_csv(path)
        cols = {h.strip(): i for i, h in enumerate(header)}
        tcols = [c for c in _TIME_COLS if c in cols]
        if len(tcols) != 1:
            raise InputError(f"{name}: header must have exactly one time column 't' or 't_s' (s); "
                             f"found {header}")
        tcol = tcols[0]
        order = (layout if isinstance(layout, RigLayout) else rig_layout(layout)).post_order
        idx, suffixes = [], set()
        for p in order:
            found = [(c, sfx) for sfx in ("", "_m", "_mm") if (c := p + sfx) in cols]
            if not found:
                raise InputError(f"{name}: missing column '{p}' (need {tcol} and {order[0]}..{order[-1]}, "
                                 f"optionally with unit suffix _m or _mm; header is {header})")
            if len(found) > 1:
                raise InputError(f"{name}: post {p} appears in several columns {[c for c, _ in found]}")
            idx.append(cols[found[0][0]])
            suffixes.add(found[0][1])
        extra = [h for h in header if h.strip() not in {tcol} | {header[i].strip() for i in idx}]
        if extra:
            raise InputError(f"{name}: unexpected column(s) {extra}; expected {tcol} and {len(order)} post columns")
        if len(suffixes) > 1:
            raise InputError(f"{name}: post columns mix units {sorted(s or '(none)' for s in suffixes)}; "
                             f"use one unit for all {len(order)}")
        sfx = suffixes.pop()
        unit = sfx[1:] if sfx else (units or "m")
        if sfx and units is not None and units != unit:
            raise InputError(f"{name}: header says '{unit}' but units={units!r} was given")
        t = data[:, cols[tcol]]
        if t.size < 2:
            raise InputError(f"{name}: need at least 2 data rows, got {t.size}")
        bad = np.nonzero(np.diff(t) <= 0.0)[0]
        if bad.size:
            k = bad[0] + 1
            raise InputError(f"{name}: line {lines[k]}, column '{tcol}': time {t[k]!r} s is not greater "
                             f"than the previous row's {t[k - 1]!r} s (line {lines[k - 1]}); time must "
                             "be strictly increasing")
        self.units = unit
        self.t = t.copy()
        self.z = data[:, idx] * _UNIT_SCALE[unit]       # (n, n_posts) m
        self.t_start, self.t_end = float(t[0]), float(t[-1])
        self.duration_s = self.t_end
        self.method = method
        if method == "cubic":
            from scipy.interpolate import CubicSpline

            self._spl = CubicSpline(self.t, self.z, axis=0, bc_type=bc_type)
            self._d1 = self._spl.derivative(1)
            self._d2 = self._spl.derivative(2)
        else:
            self._slopes = np.diff(self.z, axis=0) / np.diff(self.t)[:, None]

    def __call__(self, t):
        """(z, zd, zdd) at times t, each (len(t), n_posts)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tc = np.clip(t, self.t_start, self.t_end)
        inside = ((t >= self.t_start) & (t <= self.t_end))[:, None]
        if self.method == "cubic":
            z = self._spl(tc)
            zd = np.where(inside, self._d1(tc), 0.0)
            zdd = np.where(inside, self._d2(tc), 0.0)
        else:
            z = np.column_stack([np.interp(tc, self.t, self.z[:, j]) for j in range(self.z.shape[1])])
            k = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2)
            zd = np.where(inside, self._slopes[k], 0.0)
            zdd = np.zeros_like(z)
        return z, zd, zdd


@functools.lru_cache(maxsize=16)
def _csv_motion_cached(path: str, kwargs: tuple) -> CsvMotion:
    return CsvMotion(path, **dict(kwargs))
