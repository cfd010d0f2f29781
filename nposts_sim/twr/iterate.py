"""Drive-file iteration: identify, first drive, play / measure / correct, stop.

1. Identification: a band-limited random drive (``signals.random_drive``: per post
   independent, ``id_rms_m`` RMS, [f_lo, f_hi]) is played once; H1 and the multiple
   coherence by Welch (``frf.identify``).
2. Inverse: Tikhonov, ``beta`` relative to each line's largest singular value, zero outside
   [f_lo, f_hi], channels weighted by 1 / (their target RMS) so that every channel's
   relative error counts alike (``inverse.InverseFRF``).
3. u_1 = G r;  u_{k+1} = u_k + alpha G (r - y_k), G applied on the whole padded record
   (``target.window_record``); every drive is multiplied by a ``drive_taper_s`` half-cosine
   at the record's ends (it starts and ends at rest) and scaled down as a whole if it would
   leave the post envelope (stroke, speed, acceleration with ``envelope_margin``), with a
   warning naming the post and the limit.
4. Error of channel c at iteration k: relative RMS error on the core window,
   ``e_c = rms(B(r - y_k)) / rms(B r)``, B = the band limit [f_lo, f_hi] (the part the drive
   can correct); also reported without B ("full band") and the peak error. Stop when
   every e_c < tol ("converged"), at max_iter ("max_iter"), or on divergence: a channel
   above tol whose error grew (by more than ``growth``, 5 %: stagnation at a floor is not
   divergence) in two successive iterations, or exceeds ``div_factor`` x its
   first-iteration error ("diverged"); a rig run that goes unstable stops too ("unstable").
   Results so far are kept; the best iteration (lowest worst-channel error) is reported.
5. Optional FRF update (``frf_update="secant"``): after iteration k >= 2 (and if it does not
   stop there), a rank-one Broyden update of H per in-band line of the record's grid from
   dU = U_k - U_{k-1}, dY = Y_k - Y_{k-1} (``InverseFRF.secant_update``), and G recomputed
   from it before u_{k+1}; ``frf_lines_updated`` per iteration says on how many lines.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .frf import FRF, identify
from .inverse import InverseFRF
from .plant import post_labels
from .signals import band_limit, derivatives, end_taper, random_drive
from .target import Record


FRF_UPDATES = ("none", "secant")


@dataclass
class IterationSettings:
    alpha: float = 0.7
    tol: float = 0.05
    max_iter: int = 10
    f_lo: float = 0.3
    f_hi: float = 20.0
    beta: float = 0.05
    id_duration_s: float = 90.0
    id_rms_m: float = 0.008
    nperseg: int = 1024
    div_factor: float = 2.0
    growth: float = 1.05             # an error "grows" when it rises by more than 5 %
    drive_taper_s: float = 0.25
    envelope_margin: float = 0.95
    id_envelope_margin: float = 0.5  # the identification drive stays within half the envelope
    seed: int = 0
    frf_update: str = "none"         # none | secant (Broyden rank-one update per line, k >= 2)
    secant_min_frac: float = 0.02    # secant: skip lines with |dU| < this x its in-band maximum

    def check(self):
        from nposts_sim.errors import InputError
        if not (0.0 < self.alpha <= 4.0):
            raise InputError(f"--alpha must be in (0, 4] (0.3-1 is usual), got {self.alpha:g}")
        if not (0.0 < self.tol < 1.0):
            raise InputError(f"--tol must be in (0, 1) (relative RMS error), got {self.tol:g}")
        if self.max_iter < 1:
            raise InputError(f"--max-iter must be at least 1, got {self.max_iter}")
        if not (0.0 <= self.f_lo < self.f_hi):
            raise InputError(f"--f-lo, --f-hi: the band must satisfy 0 <= f_lo < f_hi, got "
                             f"{self.f_lo:g}, {self.f_hi:g}")
        if not (0.0 < self.id_envelope_margin <= 1.0):
            raise InputError(f"--id-margin must be in (0, 1], got {self.id_envelope_margin:g}")
        if self.beta < 0:
            raise InputError(f"--beta must be >= 0, got {self.beta:g}")
        if self.frf_update not in FRF_UPDATES:
            raise InputError(f"--frf-update must be one of {'|'.join(FRF_UPDATES)}, got {self.frf_update!r}")
        if not (0.0 < self.secant_min_frac < 1.0):
            raise InputError(f"--secant-min-frac must be in (0, 1), got {self.secant_min_frac:g}")
        return self


@dataclass
class TWRResult:
    status: str                      # converged | max_iter | diverged | unstable
    message: str
    channels: list
    iterations: list                 # per iteration: dict of errors, drive peaks, ...
    frf: FRF
    record: Record
    drives: list                     # drive (N, n_posts) per iteration
    responses: list                  # response (N, n_out) per iteration
    warnings: list = field(default_factory=list)
    id_wall_s: float = 0.0
    id_scale: float = 1.0
    posts: tuple = ()                # the drive's columns (post labels, the plant's rig)

    @property
    def best(self) -> int:
        """Index (0-based) of the iteration with the lowest worst-channel error."""
        if not self.iterations:
            return -1
        return int(np.argmin([it["max_rel_rms_error"] for it in self.iterations]))

    @property
    def ok(self) -> bool:
        return self.status == "converged"


def limit_drive(u, envelope, fs, margin, posts=None):
    """(u scaled, scale, reason or ''): the whole drive scaled so stroke, speed and
    acceleration stay within margin x the envelope's limits (per post), the move from the
    settled state (rest at mid-stroke, a sample before the drive) to the first sample
    included. ``posts``: the columns' labels for the reason (default their indices)."""
    if envelope is None:
        return u, 1.0, ""
    env = envelope.per_post(u.shape[1])
    zd, zdd = derivatives(np.vstack([np.zeros((1, u.shape[1])), u]), fs)
    worst, why = 1.0, ""
    for q, a, lim, unit in (("stroke", u, env.stroke_m, "m"), ("speed", zd, env.speed_mps, "m/s"),
                            ("acceleration", zdd, env.accel_mps2, "m/s^2")):
        pk = np.abs(a).max(axis=0)
        with np.errstate(divide="ignore"):
            room = np.where(pk > 0, lim / np.where(pk > 0, pk, 1.0), np.inf)   # limit / peak per post
        j = int(np.argmin(room))
        f = margin * lim[j] / pk[j] if pk[j] > 0 else np.inf
        if f < worst:
            label = posts[j] if posts is not None else str(j)
            worst, why = f, f"post {label} {q} {pk[j]:.4g} {unit} > {margin:g} x limit {lim[j]:g} {unit}"
    return (u * worst, worst, why) if worst < 1.0 else (u, 1.0, "")


def _rms(x, axis=0):
    return np.sqrt(np.mean(np.square(x), axis=axis))


def errors(rec: Record, y, f_lo, f_hi):
    """Per-channel error measures of response y against the record's target (core window)."""
    r = rec.r
    c = rec.core
    e = r - y
    eb = band_limit(e, rec.fs, f_lo, f_hi)[c]
    rb = band_limit(r, rec.fs, f_lo, f_hi)[c]
    rel = _rms(eb) / np.maximum(_rms(rb), 1e-300)
    rel_full = _rms(e[c]) / np.maximum(_rms(r[c]), 1e-300)
    peak = np.abs(e[c]).max(axis=0)
    rel_peak = peak / np.maximum(np.abs(r[c]).max(axis=0), 1e-300)
    return rel, rel_full, peak, rel_peak


def _record_iteration(k, rec, u, y, scale, why, s, channels, wall, posts):
    rel, rel_full, peak, rel_peak = errors(rec, y, s.f_lo, s.f_hi)
    zd, zdd = derivatives(u, rec.fs)
    j = int(np.argmax(rel))
    return {"iteration": k, "rel_rms_error": dict(zip(channels, rel.tolist())),
            "rel_rms_error_full_band": dict(zip(channels, rel_full.tolist())),
            "peak_error": dict(zip(channels, peak.tolist())),
            "rel_peak_error": dict(zip(channels, rel_peak.tolist())),
            "max_rel_rms_error": float(rel.max()), "worst_channel": channels[j],
            "drive_peak_m": dict(zip(posts, np.abs(u).max(axis=0).tolist())),
            "drive_peak_speed_mps": float(np.abs(zd).max()),
            "drive_peak_accel_mps2": float(np.abs(zdd).max()),
            "drive_rms_m": dict(zip(posts, _rms(u).tolist())),
            "drive_scale": scale, "envelope_note": why, "wall_s": wall}


def _divergence(hist, s, channels):
    """'' or a message naming the iteration and channel (hist: list of (n_out,) errors)."""
    k = len(hist)
    e = np.asarray(hist)
    for j, c in enumerate(channels):
        now = e[-1, j]
        if now < s.tol:
            continue
        g = s.growth
        if k >= 3 and e[-1, j] > g * e[-2, j] and e[-2, j] > g * e[-3, j]:
            return (f"diverged at iteration {k}: channel {c} error grew for 2 iterations "
                    f"({e[-3, j]:.1%} -> {e[-2, j]:.1%} -> {now:.1%}); lower --alpha or raise --beta")
        if k >= 2 and now > s.div_factor * e[0, j]:
            return (f"diverged at iteration {k}: channel {c} error {now:.1%} exceeds "
                    f"{s.div_factor:g} x its first-iteration error {e[0, j]:.1%}; lower --alpha "
                    "or raise --beta")
    return ""


def identify_plant(plant, s: IterationSettings, progress=None):
    """Play the random identification drive; returns (FRF, drive scale, warnings, wall s)."""
    fs = plant.fs
    n = int(round(s.id_duration_s * fs))
    u = random_drive(n, plant.n_in, fs, s.id_rms_m, s.f_lo, s.f_hi, seed=s.seed)
    u, scale, why = limit_drive(u, getattr(plant, "envelope", None), fs, s.id_envelope_margin,
                                post_labels(plant))
    warn = [f"identification drive scaled by {scale:.3f}: {why}"] if why else []
    t0 = time.perf_counter()
    y = plant.play(u, progress=progress)
    wall = time.perf_counter() - t0
    return identify(u, y, fs, s.nperseg), scale, warn, wall


def iterate(plant, rec: Record, channels, s: IterationSettings | None = None, frf=None,
            progress=None, log=None) -> TWRResult:
    """Run the iteration on ``plant`` towards ``rec`` (target record of ``channels``)."""
    from nposts_sim.core import SolverInstability
    from nposts_sim.errors import InputError
    s = (s or IterationSettings()).check()
    log = log or (lambda msg: None)
    warnings, id_wall, id_scale = [], 0.0, 1.0
    if frf is None:
        log(f"identifying the FRF: playing a {s.id_duration_s:g} s random drive "
            f"({s.id_rms_m * 1e3:g} mm RMS, {s.f_lo:g}-{s.f_hi:g} Hz) ...")
        frf, id_scale, w, id_wall = identify_plant(plant, s, progress)
        log(f"FRF identified ({id_wall:.1f} s)")
        warnings += w
        for m in w:
            log(m)
    rms_t = _rms(rec.r[rec.core])
    flat = [c for c, v in zip(channels, rms_t) if not v > 0]
    if flat:
        raise InputError(f"target channel(s) {flat} do not move in the window: relative error "
                         "undefined; leave them out with --channels")
    inv = InverseFRF(frf, s.f_lo, s.f_hi, s.beta, weights=1.0 / rms_t)
    fs = rec.fs
    taper = end_taper(rec.r.shape[0], int(round(s.drive_taper_s * fs)))[:, None]
    env = getattr(plant, "envelope", None)
    posts = post_labels(plant)
    iters, drives, resp, hist = [], [], [], []
    status, message = "max_iter", ""
    u = np.zeros((rec.r.shape[0], plant.n_in))
    y = np.zeros_like(rec.r)
    for k in range(1, s.max_iter + 1):
        step = 1.0 if k == 1 else s.alpha
        u = (u + step * inv.apply(rec.r - y, fs)) * taper
        u, scale, why = limit_drive(u, env, fs, s.envelope_margin, posts)
        if why:
            msg = f"iteration {k}: drive scaled by {scale:.3f} to stay in the envelope ({why})"
            warnings.append(msg)
            log(msg)
        log(f"iteration {k}: playing the drive ...")
        t0 = time.perf_counter()
        try:
            y = plant.play(u, progress=progress)
        except SolverInstability as exc:
            status = "unstable"
            message = f"iteration {k}: the rig run became unstable, stopped: {exc}"
            break
        it = _record_iteration(k, rec, u, y, scale, why, s, channels, time.perf_counter() - t0,
                               posts)
        iters.append(it)
        drives.append(u.copy())
        resp.append(y.copy())
        hist.append(np.array([it["rel_rms_error"][c] for c in channels]))
        log(f"iteration {k}: worst {it['worst_channel']} {it['max_rel_rms_error']:.2%}, "
            f"median {np.median(hist[-1]):.2%}")
        if it["max_rel_rms_error"] < s.tol:
            status = "converged"
            message = (f"converged at iteration {k}: every channel's relative RMS error < "
                       f"{s.tol:.1%} (worst {it['worst_channel']} {it['max_rel_rms_error']:.2%})")
            break
        div = _divergence(hist, s, channels)
        if div:
            status, message = "diverged", div
            break
        if s.frf_update == "secant" and k >= 2:
            upd = inv.secant_update(drives[-1] - drives[-2], resp[-1] - resp[-2], fs,
                                    s.secant_min_frac)
            it["frf_lines_updated"] = int(upd.sum())
    if status == "max_iter":
        last = iters[-1]
        message = (f"not converged after {s.max_iter} iterations: worst channel "
                   f"{last['worst_channel']} at {last['max_rel_rms_error']:.2%} (tolerance {s.tol:.1%})")
    return TWRResult(status, message, list(channels), iters, frf, rec, drives, resp, warnings,
                     id_wall, id_scale, tuple(posts))
