"""The post envelope (stroke, speed, acceleration): checking commands and shaping them.

* :class:`Envelope` - the limits, from ``config/rig.yaml`` (``Envelope.from_config()``): each
  a number (every post alike) or an ``(n_posts,)`` array (one per post; the rig layout's, a
  rig file may give posts their own envelope, rig/layout.py).
* :meth:`Envelope.check` - which posts exceed which limit, when, and by how much.
* :class:`CommandShaper` - stateful per-post limiter for a stream of targets at a fixed
  sample period (used by the rig node). Per sample: targets clamped to the stroke; desired
  velocity = target velocity (feed-forward, ``(target_k - target_{k-1})/dt``) plus a closing
  velocity on the lag limited by an exact discrete braking-distance rule (so a post comes to
  rest exactly on a fixed target, without overshoot); then limited by the speed limit, by
  the braking distance to either end of the stroke, and to a velocity change of
  ``accel*dt``. An in-envelope command (all 38 matrix runs) passes through unchanged.

Braking rule (derivation). Work in units ``q = a dt`` (velocity) and ``h = a dt^2``
(distance); the position update is ``z += v_new dt`` (symplectic Euler). From velocity
``U`` (applied this sample) the least distance needed to stop is reached by braking
``U-1, U-2, ...`` to 0; with this sample's step included it is
``f(U) = (m+1) U - m (m+1)/2`` for ``U`` in ``(m, m+1]``: continuous, increasing,
``f(m) = m(m+1)/2``. The largest admissible velocity for a remaining distance ``D`` is its
inverse, ``U_b(D) = D/(m+1) + m/2`` with ``m = floor((sqrt(8 D + 1) - 1)/2)``; for ``D < 1``
this is ``U = D`` (land exactly). If ``U_prev`` was admissible, ``U_prev - 1`` is admissible
after the step, so the acceleration clip never forces an overshoot of a fixed target. The
same rule applied to the distances to the stroke ends keeps the window
``[-U_b(S+z), U_b(S-z)]`` intersecting the acceleration window ``[v-a dt, v+a dt]`` at
every sample, so position, speed and acceleration limits hold together and the final
stroke clamp is only a safety net against rounding. A moving target may be overshot
(physically unavoidable when it stops faster than ``accel`` allows) unless the envelope of
the targets in play is known: ``step(target, bounds)`` applies the same braking rule to it.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from nposts_sim.core.config import JIT
from nposts_sim.errors import EnvelopeError, InputError

QUANTITIES = ("stroke", "speed", "accel")
_UNITS = {"stroke": "m", "speed": "m/s", "accel": "m/s^2"}


class Violation(NamedTuple):
    post: str               # post label ('L1'..'R6' on the reference rig)
    post_index: int
    quantity: str           # 'stroke' | 'speed' | 'accel'
    limit: float            # SI
    n_samples: int          # samples beyond the limit
    first_index: int
    first_t: float          # s (sample index * period if no time given)
    worst_index: int
    worst_t: float
    worst_value: float      # signed value at the worst sample (SI)
    excess: float           # |worst_value| - limit (SI)
    start: bool = False     # the move from the settled state to the first sample

    def describe(self) -> str:
        u = _UNITS[self.quantity]
        if self.start:
            return (f"post {self.post}: the move from the settled state (rest at mid-stroke) to the "
                    f"first sample at t={self.first_t:.4f} s needs {self.quantity} "
                    f"{self.worst_value:+.4g} {u}, beyond the limit {self.limit:.4g} {u}")
        return (f"post {self.post}: {self.quantity} {self.worst_value:+.4g} {u} at t={self.worst_t:.4f} s "
                f"exceeds the limit {self.limit:.4g} {u} by {self.excess:.3g} {u} "
                f"({self.n_samples} samples, first at t={self.first_t:.4f} s)")


class EnvelopeReport(NamedTuple):
    ok: bool
    violations: tuple       # of Violation
    peak: dict              # quantity -> (n_posts,) max |value| per post
    limits: dict            # quantity -> (n_posts,) limit per post

    def summary(self) -> str:
        if self.ok:
            def closest(q):       # the post nearest its limit
                j = int(np.argmax(self.peak[q] / self.limits[q]))
                return f"{self.peak[q][j]:.4g}/{self.limits[q][j]:.4g}"
            pk = ", ".join(f"{q} {closest(q)} {_UNITS[q]}" for q in QUANTITIES)
            return f"within the envelope (peak/limit: {pk})"
        if len(self.violations) <= 3:
            return "; ".join(v.describe() for v in self.violations)
        worst = self.violations
        posts = [p for _, p in sorted({(v.post_index, v.post) for v in worst[2:]})]
        return ("; ".join(v.describe() for v in worst[:2]) +
                f"; and {len(worst) - 2} more violation(s) on posts {', '.join(posts)}")

    def raise_if_violated(self, what: str = "post command") -> None:
        if not self.ok:
            raise EnvelopeError(f"{what} exceeds the rig envelope: {self.summary()}")


class Envelope(NamedTuple):
    """Post limits: |z| <= stroke_m about mid-stroke, |zd| <= speed_mps, |zdd| <= accel_mps2.
    Each limit a number (every post) or an (n_posts,) array, post order (one per post)."""
    stroke_m: float
    speed_mps: float
    accel_mps2: float

    @classmethod
    def from_config(cls, path=None) -> "Envelope":
        """From the ``envelope`` section of ``config/rig.yaml`` (or ``path``): the rig layout's."""
        from nposts_sim.rig.layout import rig_layout

        return rig_layout(path).envelope

    def per_post(self, n: int) -> "Envelope":
        """The limits as (n,) float arrays (a number repeated; an array checked for its length)."""
        out = []
        for q, v in zip(QUANTITIES, self):
            a = np.asarray(v, dtype=float)
            if a.ndim not in (0, 1) or (a.ndim == 1 and a.shape[0] != n):
                raise InputError(f"envelope: {q} limit must be a number or one per post ({n}), "
                                 f"got shape {a.shape}")
            out.append(np.array(np.broadcast_to(a, (n,)), dtype=float))
        return Envelope(*out)

    def post(self, i: int) -> "Envelope":
        """Post i's limits (numbers)."""
        return Envelope(*(float(np.asarray(v, dtype=float).reshape(-1)[i] if np.ndim(v) else v)
                          for v in self))

    @property
    def uniform(self) -> bool:
        """Every post has the same limits."""
        return all(np.ptp(np.asarray(v, dtype=float)) == 0.0 for v in self)

    def describe(self) -> str:
        """'stroke 0.15 m, speed 1 m/s, accel 30 m/s^2' (ranges 'lo..hi' where posts differ)."""
        def one(v):
            a = np.asarray(v, dtype=float)
            return f"{a.min():g}" if np.ptp(a) == 0.0 else f"{a.min():g}..{a.max():g}"
        return ", ".join(f"{q} {one(v)} {_UNITS[q]}" for q, v in zip(QUANTITIES, self))

    def check(self, z, zd, zdd, t=None, sample_period=None, rtol=1e-9,
              from_rest=None, names=None) -> EnvelopeReport:
        """Check ``(n, n_posts)`` displacement/velocity/acceleration arrays against the limits.
        ``names``: the post labels for the report (the layout's post order; default the
        column indices).

        ``t`` (n,) gives the times for the report (else ``index * sample_period``, else the
        index). A sample violates a limit when ``|x| > limit * (1 + rtol)``; the default
        ``rtol = 1e-9`` only forgives floating-point rounding of a command that sits exactly
        on a limit.

        ``from_rest=T`` (s) also checks the move from the settled state (at rest at
        mid-stroke) to the first sample within one sample period ``T``, as the rig's own
        command stream moves (``z += v T``): it needs the speed ``|z0|/T`` and the
        acceleration ``max(|z0|/T^2, |zd0|/T)`` (the position step, or the velocity step to
        the first sample's velocity). At 205 Hz the 30 m/s^2 limit admits a first sample
        within 0.71 mm of mid-stroke moving at up to 0.146 m/s.
        """
        n_posts = np.shape(z)[-1] if names is None else len(names)
        names = _post_labels(names, n_posts)
        arrs = {}
        for q, a in zip(QUANTITIES, (z, zd, zdd)):
            a = np.asarray(a, dtype=float)
            if a.ndim == 1:
                a = a[None, :]
            if a.ndim != 2 or a.shape[1] != len(names):
                raise InputError(f"envelope check: {q} array must have shape (n, {len(names)}), got {a.shape}")
            arrs[q] = a
        n = arrs["stroke"].shape[0]
        if any(a.shape[0] != n for a in arrs.values()):
            raise InputError("envelope check: z, zd and zdd must have the same number of rows")
        if t is not None:
            tt = np.asarray(t, dtype=float).reshape(-1)
            if tt.shape[0] != n:
                raise InputError(f"envelope check: t has {tt.shape[0]} samples, z has {n}")
        else:
            tt = np.arange(n) * (sample_period if sample_period is not None else 1.0)
        limits = dict(zip(QUANTITIES, self.per_post(len(names))))   # (n_posts,) each
        viol, peak = [], {}
        for q in QUANTITIES:
            a = arrs[q]
            mag = np.abs(a)
            if not np.all(np.isfinite(a)):
                bad = np.argwhere(~np.isfinite(a))[0]
                raise InputError(f"envelope check: {q} of post {names[bad[1]]} is not finite "
                                 f"at sample {bad[0]}")
            peak[q] = mag.max(axis=0) if n else np.zeros(len(names))
            over = mag > limits[q] * (1.0 + rtol)
            for j in np.nonzero(over.any(axis=0))[0]:
                idx = np.nonzero(over[:, j])[0]
                w = int(np.argmax(mag[:, j]))
                lim = float(limits[q][j])
                viol.append(Violation(names[j], int(j), q, lim, int(idx.size), int(idx[0]),
                                      float(tt[idx[0]]), w, float(tt[w]), float(a[w, j]),
                                      float(mag[w, j] - lim)))
        if from_rest is not None and n:
            viol += self._start_violations(arrs["stroke"][0], arrs["speed"][0], float(tt[0]),
                                           float(from_rest), limits, rtol, names)
        return EnvelopeReport(not viol, tuple(viol), peak, limits)

    @staticmethod
    def _start_violations(z0, zd0, t0, T, limits, rtol, names):
        if not (T > 0 and math.isfinite(T)):
            raise InputError(f"envelope check: from_rest must be a positive sample period, got {T!r}")
        need = {"speed": z0 / T,
                "accel": np.where(np.abs(z0) / T ** 2 >= np.abs(zd0) / T, z0 / T ** 2, zd0 / T)}
        out = []
        for q in ("speed", "accel"):
            for j in np.nonzero(np.abs(need[q]) > limits[q] * (1.0 + rtol))[0]:
                v, lim = float(need[q][j]), float(limits[q][j])
                out.append(Violation(names[j], int(j), q, lim, 1, 0, t0, 0, t0, v,
                                     abs(v) - lim, True))
        return out

    def clamp(self, z, sample_period, names=None):
        """Shape the target samples ``z`` (n, n_posts) into the envelope from the settled state
        (:class:`CommandShaper`, as the rig node shapes its commands). Returns
        ``(z, zd, zdd, note)``: the shaped samples, their speed and acceleration per sample,
        and a one-line note of what was changed (posts, samples, largest deviation; ``names``:
        the post labels, default the column indices)."""
        z = np.asarray(z, dtype=float)
        sh = CommandShaper(self, sample_period, n=z.shape[1])
        zs, zd, zdd = sh.shape(z)
        dev = np.abs(zs - z)
        names = _post_labels(names, z.shape[1])
        posts = [names[j] for j in np.nonzero(sh.limited_count)[0]]
        j = int(np.argmax(dev.max(axis=0)))
        k = int(np.argmax(dev[:, j]))
        note = (f"drive clamped to the envelope (--clamp): {int(sh.limited_count.sum())} post samples "
                f"changed on {len(posts)} posts ({', '.join(posts)}); largest change "
                f"{dev[k, j] * 1e3:.2f} mm on post {names[j]} at sample {k}") if posts else \
            "drive within the envelope: --clamp changed nothing"
        return zs, zd, zdd, note


def _post_labels(names, n):
    """The post labels of a report: ``names`` (the layout's post order), else the indices."""
    if names is None:
        return tuple(str(j) for j in range(n))
    if len(names) != n:
        raise InputError(f"envelope check: {len(names)} post names for {n} posts")
    return tuple(names)


def load_envelope(path=None) -> Envelope:
    return Envelope.from_config(path)


class CommandShaper:
    """Per-post second-order limiter for a stream of target positions (period ``dt``).

    ``step(target)`` advances one sample and returns the shaped positions ``(n,)`` - the
    shaper's own buffer, overwritten on the next call (copy it to keep it). After a step,
    ``z``, ``v`` (m/s) and ``a`` (m/s^2, the velocity change of that sample / dt) hold the
    state. Guarantees (up to floating-point rounding): ``|z| <= stroke``, ``|v| <= speed``,
    ``|a| <= accel``; a fixed target inside the stroke is reached exactly in finite time,
    without overshoot, from any admissible state (e.g. rest). Counters:
    ``limited_count[i]`` - samples in which post i did not reach its (raw) target;
    ``clamped_count[i]`` - samples whose target was outside the stroke;
    ``speed_limited_count[i]`` / ``accel_limited_count[i]`` - samples in which the speed /
    acceleration limit was binding (the desired velocity, feed-forward plus closing, was
    beyond it and the shaped one sits on it); ``limited_samples`` etc. count the samples in
    which any post was.
    All per-sample work uses preallocated buffers (no allocation in ``step``).
    """

    _LAND_TOL = 1e-12   # m: a post within this of its target is put exactly on it (rounding)

    def __init__(self, envelope: Envelope, dt: float, n: int | None = None, z0=None, v0=None):
        if not (dt > 0 and math.isfinite(dt)):
            raise InputError(f"CommandShaper: dt must be a positive finite period (s), got {dt!r}")
        self.dt = float(dt)
        if n is None:                    # the posts of a per-post envelope
            sizes = {np.size(v) for v in envelope if np.ndim(v)}
            if len(sizes) != 1:
                raise InputError("CommandShaper: give the number of posts n (the envelope's "
                                 "limits are numbers)")
            n = sizes.pop()
        self.n = int(n)
        self.envelope = Envelope(*envelope).per_post(self.n)    # (n,) limits per post
        self._q = self.envelope.accel_mps2 * self.dt            # velocity quantum a dt (n,)
        self._h = self.envelope.accel_mps2 * self.dt * self.dt  # distance unit a dt^2 (n,)
        self.z = np.zeros(self.n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.limited_count = np.zeros(self.n, dtype=np.int64)
        self.clamped_count = np.zeros(self.n, dtype=np.int64)
        self.speed_limited_count = np.zeros(self.n, dtype=np.int64)
        self.accel_limited_count = np.zeros(self.n, dtype=np.int64)
        self.samples_limited = dict(speed=0, accel=0, any=0, clamped=0)
        self.steps = 0
        self._tgt = np.empty(self.n)
        self._tc_prev = np.zeros(self.n)
        self._lo = np.empty(self.n)              # stand-ins for bounds=None (the kernel's types)
        self._hi = np.empty(self.n)
        self._mask = np.empty(self.n, dtype=bool)      # per post, this sample: clamped
        self._mask2 = np.empty(self.n, dtype=bool)     # limited
        self._speed = np.empty(self.n, dtype=bool)     # speed limit binding
        self._accel = np.empty(self.n, dtype=bool)     # acceleration limit binding
        self.reset(z0, v0)

    def reset(self, z0=None, v0=None) -> None:
        """Set the state (default: at rest at mid-stroke) and zero the counters."""
        self.z[:] = 0.0 if z0 is None else np.clip(np.asarray(z0, dtype=float), -self.envelope.stroke_m,
                                                     self.envelope.stroke_m)
        self.v[:] = 0.0 if v0 is None else np.clip(np.asarray(v0, dtype=float), -self.envelope.speed_mps,
                                                     self.envelope.speed_mps)
        self.a[:] = 0.0
        self._tc_prev[:] = self.z               # first target's jump is treated as feed-forward
        self.limited_count[:] = 0
        self.clamped_count[:] = 0
        self.speed_limited_count[:] = 0
        self.accel_limited_count[:] = 0
        self.samples_limited.update(speed=0, accel=0, any=0, clamped=0)
        self.steps = 0

    def step(self, target, bounds=None) -> np.ndarray:
        """Advance one sample towards ``target`` (n,) m; returns the shaped positions (n,).

        ``bounds`` = (lo, hi) (n,) m, optional: the envelope of the targets known to be in
        play (e.g. the commands of a timeline still ahead and the one reached last). The
        posts then also keep the braking distance to it, as to the stroke's ends, so they do
        not pass it; the braking it asks for never exceeds the acceleration limit (a bound
        that moves inwards past a moving post is approached at full deceleration instead).
        One compiled kernel per sample (_shape_step: the per-post rule of the module doc)."""
        np.copyto(self._tgt, target)
        if bounds is None:
            lo, hi, on = self._lo, self._hi, False
        else:
            lo, hi, on = bounds[0], bounds[1], True
        flags = _shape_step(self._tgt, self.z, self.v, self.a, self._tc_prev, self._mask, self._mask2,
                            self._speed, self._accel, lo, hi, on, self.envelope.stroke_m, self.envelope.speed_mps, self._q,
                            self._h, self.dt, self._LAND_TOL, self._BIND_RTOL)   # limits (n,) per post
        self.clamped_count += self._mask
        self.limited_count += self._mask2
        self.speed_limited_count += self._speed
        self.accel_limited_count += self._accel
        sl = self.samples_limited
        sl["clamped"] += bool(flags & 1)
        sl["any"] += bool(flags & 2)
        sl["speed"] += bool(flags & 4)
        sl["accel"] += bool(flags & 8)
        self.steps += 1
        return self.z

    _BIND_RTOL = 1e-9   # a limit is binding when the shaped value is on it to rounding

    def shape(self, targets):
        """Run a whole ``(n_samples, n)`` target array; returns new arrays ``(z, zd, zdd)``."""
        targets = np.asarray(targets, dtype=float)
        if targets.ndim != 2 or targets.shape[1] != self.n:
            raise InputError(f"CommandShaper.shape: targets must have shape (n_samples, {self.n}), "
                             f"got {targets.shape}")
        z = np.empty_like(targets)
        zd = np.empty_like(targets)
        zdd = np.empty_like(targets)
        for k in range(targets.shape[0]):
            z[k] = self.step(targets[k])
            zd[k] = self.v
            zdd[k] = self.a
        return z, zd, zdd


@njit(**JIT)
def _brake(dist, q, h):
    """Largest admissible speed (m/s) for the distance dist (>= 0, m): U_b(D) = D/(m+1) + m/2,
    m = floor((sqrt(8D+1)-1)/2), D = dist/(a dt^2), in units q = a dt (module doc)."""
    d = max(dist / h, 0.0)
    m = math.floor((math.sqrt(d * 8.0 + 1.0) - 1.0) * 0.5)
    return (d / (m + 1.0) + m * 0.5) * q


@njit(**JIT)
def _shape_step(tgt, z, v, a, tc_prev, clamped, limited, speed_lim, accel_lim, b_lo, b_hi, bounded,
                stroke, speed, qs, hs, dt, land_tol, bind_rtol):
    """One sample of CommandShaper for every post, in place (z, v, a, tc_prev; the per-post
    flags); returns the sample's bits: 1 clamped, 2 limited, 4 speed-, 8 accel-limited.
    stroke, speed, qs = accel dt, hs = accel dt^2: (n,) per post."""
    bits = 0
    for i in range(tgt.size):
        S, V, q, h = stroke[i], speed[i], qs[i], hs[i]
        tc = min(max(tgt[i], -S), S)             # stroke clamp of the target
        clamped[i] = tc != tgt[i]
        # feed-forward (tc_k - tc_{k-1})/dt and relative braking on the lag tc_{k-1} - z_{k-1}
        e = tc_prev[i] - z[i]
        vn = (tc - tc_prev[i]) / dt + math.copysign(_brake(abs(e), q, h), e)
        # speed limit and stroke protection (braking distance to either end of the stroke)
        hi = min(_brake(S - z[i], q, h), V)
        lo = -min(_brake(S + z[i], q, h), V)
        if bounded:                              # the envelope of the targets in play, softened
            hi = min(hi, max(_brake(max(b_hi[i] - z[i], 0.0), q, h), v[i] - q))
            lo = max(lo, min(-_brake(max(z[i] - b_lo[i], 0.0), q, h), v[i] + q))
        # acceleration window |v_new - v| <= a dt (always intersects [lo, hi], module doc)
        lo = max(lo, v[i] - q)
        hi = min(hi, v[i] + q)
        vd = vn                                  # desired velocity, for the counters
        vn = min(max(vn, lo), hi)
        speed_lim[i] = abs(vd) > V * (1.0 + bind_rtol) and abs(vn) >= V * (1.0 - bind_rtol)
        accel_lim[i] = abs(vd - v[i]) > q * (1.0 + bind_rtol) and abs(vn - v[i]) >= q * (1.0 - bind_rtol)
        a[i] = (vn - v[i]) / dt
        v[i] = vn
        zi = z[i] + vn * dt
        if abs(tc - zi) <= land_tol:             # land exactly when within rounding of the target
            zi = tc
        z[i] = min(max(zi, -S), S)               # safety net; inactive in exact arithmetic
        tc_prev[i] = tc
        limited[i] = z[i] != tgt[i]
        bits |= (1 if clamped[i] else 0) | (2 if limited[i] else 0) | (4 if speed_lim[i] else 0) \
            | (8 if accel_lim[i] else 0)
    return bits
