"""Least-squares calibration over the comparator's residuals, with intervals and identifiability.

Residuals: simulated minus measured road-arm angle (rad), every arm, every measured sample in
each bag's window (the comparator's RMS error is their RMS). scipy.optimize.least_squares
(trust-region reflective, bounds from calib/params.py, x_scale = the parameters' scales)
minimises their sum of squares. The Jacobian is by forward differences (step STEP_FRACTION of
each parameter's scale, backwards at an upper bound): one model run per parameter, all of
them submitted to the engine at once (nposts_sim/engine.py); evaluations are cached by x.
Options (docs/calibration.md): rank-one Broyden updates between full Jacobians, or grouped
(coloured) Jacobians that perturb one parameter of every wheel per run and read each arm's own
columns, as a first stage followed by the full-Jacobian fit from its end point
(calib/jacobian.py); and trials settled from the base scene's settled state (rig/settle.py).

At the optimum x*, with J the Jacobian there, m residuals and n parameters:
  s^2 = |r|^2 / (m - n)                     residual variance
  C = s^2 (J^T J)^-1 (1+rho)/(1-rho)        covariance (Gauss-Newton, no truncation), rho
                                            the residuals' lag-1 autocorrelation
  x*_j +- 1.96 sqrt(C_jj)                   95 % confidence interval
  corr_jk = C_jk / sqrt(C_jj C_kk)
and the singular values of J (columns scaled by the parameters' scales) are reported.
A parameter is *not identifiable* (reported without a number) when
  - it has no sensitivity: changing it by its whole scale moves the residual vector by less
    than one residual standard deviation, |J_j| scale_j < s (a wheel that never moves, a pan
    position on bolted wheels), or
  - its interval's half-width exceeds its resolution (calib/params.py): the data leave it
    free, alone or along a direction shared with a correlated parameter (named, with rho).
The factor (1+rho)/(1-rho) (an AR(1) model of the residual series) widens the intervals where
the residuals are correlated in time (a model error, or noise in the measured drive passed
through the model) instead of independent noise; it is 1 for white residuals.
"""
from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares

from nposts_sim.errors import InputError, NpostsError

from .evaluate import measured, simulate_bags
from .jacobian import Jacobians, grouped
from .params import STEP_FRACTION, ParamSet

Z95 = 1.959963984540054
CORRELATED = 0.95         # |rho| above which the partner is named


SETTLES = ("warm", "cold")


def _eval_item(scene, bags, base=None):
    """(simulated arms per bag or 'unstable: ...', worker CPU s, simulated s) of one run."""
    from nposts_sim.core import SolverInstability
    c0 = time.process_time()
    stats = {}
    try:
        out = simulate_bags(scene, bags, base=base, stats=stats)
    except SolverInstability as exc:
        out = f"unstable: {exc}"
    return out, time.process_time() - c0, stats.get("simulated_s", 0.0)


class Evaluator:
    """Residual vectors r(x), evaluated on the engine, cached by x. settle: "cold" (each trial
    settles from scratch) or "warm" (from the base scene's settled state, rig/settle.py: its
    rest pose may differ from a cold one's within the torsion bars' friction band).
    Counts the model runs, their workers' CPU seconds and simulated seconds."""

    def __init__(self, pset: ParamSet, bags, engine, settle="cold"):
        if settle not in SETTLES:
            raise InputError(f"--settle: {settle!r} is not one of {', '.join(SETTLES)}")
        self.pset, self.bags, self.engine = pset, [tuple(b) for b in bags], engine
        self.base = pset.base_scene() if settle == "warm" else None
        self.meas = measured(self.bags, pset.layout)
        self.cache = {}
        self.runs = 0
        self.cpu_s = self.simulated_s = 0.0
        self.points = []          # every x asked of fun(), in order (calib/jacobian.py)

    def residuals(self, X):
        X = [np.asarray(x, float) for x in X]
        todo = [x for x in X if x.tobytes() not in self.cache]
        uniq = {x.tobytes(): x for x in todo}
        if uniq:
            scenes = [self.pset.scene(x) for x in uniq.values()]
            outs = self.engine.map(_eval_item, scenes, self.bags, self.base)
            self.runs += len(scenes)
            self.cpu_s += sum(o[1] for o in outs)
            self.simulated_s += sum(o[2] for o in outs)
            for (k, x), (o, _, _) in zip(uniq.items(), outs):
                if isinstance(o, str):
                    vals = ", ".join(f"{n}={v:.6g}" for n, v in zip(self.pset.names, x))
                    raise NpostsError(f"calibration: the model at {vals} is {o}")
                self.cache[k] = np.concatenate([(s - m).ravel()
                                                for s, (_, m) in zip(o, self.meas)])
        return [self.cache[x.tobytes()] for x in X]

    def blocks(self, r):
        """The residual vector as one (n_i, n_posts) series per bag."""
        out, i = [], 0
        for _, m in self.meas:
            out.append(r[i:i + m.size].reshape(m.shape))
            i += m.size
        return out

    def fun(self, x):
        self.points.append(np.asarray(x, float).tobytes())
        return self.residuals([x])[0]

    def steps(self, x):
        """Forward-difference steps: STEP_FRACTION of the scales, backwards at an upper bound."""
        h = STEP_FRACTION * self.pset.scale
        return np.where(np.asarray(x, float) + h > self.pset.hi, -h, h)

    @property
    def row_arm(self):
        """The arm (post index) of every residual row."""
        return np.concatenate([np.tile(np.arange(m.shape[1]), m.shape[0]) for _, m in self.meas])

    def jac(self, x):
        """The full forward-difference Jacobian: n + 1 model runs, submitted at once."""
        x = np.asarray(x, float)
        h = self.steps(x)
        pts = [x] + [x + np.eye(x.size)[j] * h[j] for j in range(x.size)]
        rs = self.residuals(pts)
        return np.column_stack([(rs[j + 1] - rs[0]) / h[j] for j in range(x.size)])

    def grouped_jac(self, x):
        """The grouped (coloured) forward-difference Jacobian, calib/jacobian.py: one model
        run per group (4 for 4 kinds x 12 wheels) + the base."""
        return grouped(self.residuals, x, self.steps(x), self.pset.param_arm, self.row_arm)


class Fit(NamedTuple):
    names: list
    x0: np.ndarray
    x: np.ndarray
    sigma: np.ndarray         # standard deviations (nan where not identifiable)
    half95: np.ndarray
    identifiable: np.ndarray  # bool
    reason: list              # '' or why not
    corr: np.ndarray          # (n, n)
    singular_values: np.ndarray
    sensitivity: np.ndarray   # |J_j| scale_j / s
    s: float                  # residual standard deviation (rad)
    rho: float                # lag-1 autocorrelation of the residuals (serial_inflation)
    rms0: float               # RMS residual at the start (rad)
    rms: float                # at the optimum
    m: int
    nfev: int
    runs: int
    wall_s: float
    status: str
    cpu_s: float = 0.0        # the model runs' worker CPU time
    simulated_s: float = 0.0  # the model runs' simulated time (settles and bags)
    jacobians: int = 0        # full finite-difference Jacobians (the final one included)
    updates: int = 0          # Broyden updates
    grouped: int = 0          # grouped (coloured) Jacobians
    x_grouped: np.ndarray = None   # a grouped fit's first stage's end point
    grouped_offset: float = float("nan")   # its distance from the estimate, in sigma (largest)


def serial_inflation(blocks):
    """(1 + rho) / (1 - rho), rho the lag-1 autocorrelation of the residual series (pooled over
    arms and bags): the variance factor of a mean of AR(1) residuals against white ones, so the
    intervals widen where the residuals are a correlated model error rather than noise. 1 for
    white residuals; never below 1."""
    num = den = 0.0
    for b in blocks:
        b = b - b.mean(axis=0)
        num += float(np.sum(b[1:] * b[:-1]))
        den += float(np.sum(b * b))
    rho = min(max(num / den, 0.0), 0.99) if den > 0 else 0.0
    return (1.0 + rho) / (1.0 - rho), rho


def uncertainty(J, r, scale, resolution, names, blocks=None):
    """(sigma, half95, identifiable, reason, corr, singular values, sensitivity, s).
    blocks: the residuals as series (list of (n_i, n_posts)) for the serial-correlation factor."""
    m, n = J.shape
    s = float(np.sqrt(r @ r / max(m - n, 1)))
    infl = serial_inflation(blocks)[0] if blocks else 1.0
    Js = J * scale
    sens = np.linalg.norm(Js, axis=0) / s if s > 0 else np.full(n, np.inf)
    sv = np.linalg.svd(Js, compute_uv=False)
    live = sens >= 1.0
    sigma = np.full(n, np.nan)
    corr = np.full((n, n), np.nan)
    if live.any():
        U, S, Vt = np.linalg.svd(Js[:, live], full_matrices=False)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            Cs = (Vt.T / S ** 2) @ Vt * s ** 2 * infl  # covariance of the scaled parameters
            sd = np.sqrt(np.diag(Cs))
            sigma[live] = sd * scale[live]
            corr[np.ix_(live, live)] = Cs / np.outer(sd, sd)
    half = Z95 * sigma
    ok = live & np.isfinite(half) & (half <= resolution)
    reason = []
    for j in range(n):
        if not live[j]:
            reason.append(f"no sensitivity: a change by its scale moves the residuals by "
                          f"{sens[j]:.2g} residual sigma")
        elif not ok[j]:
            c = np.where(np.arange(n) == j, 0.0, np.abs(np.nan_to_num(corr[j])))
            k = int(np.argmax(c))
            why = f"95 % interval +-{half[j]:.3g} wider than its resolution {resolution[j]:.3g}"
            if c[k] >= CORRELATED:
                why += f"; correlated with {names[k]} (rho {corr[j, k]:+.3f})"
            reason.append(why)
        else:
            reason.append("")
    return sigma, half, ok, reason, corr, sv, sens, s


def calibrate(pset: ParamSet, bags, engine, max_nfev=20, log=print, settle="cold",
              jacobian="fd", every=3, ev=None):
    """The fit (class Fit). settle: Evaluator's; jacobian / every: calib/jacobian.py's. The
    intervals are from a full finite-difference Jacobian at the optimum whatever `jacobian`.
    ev: an Evaluator to use (its cache and counts then stay with the caller)."""
    ev = ev or Evaluator(pset, bags, engine, settle=settle)
    t0 = time.perf_counter()
    r0 = ev.fun(pset.x0)
    it = {"n": 0}

    def solve(x0, jacs, max_nfev):
        def jac(x):
            it["n"] += 1
            full = jacs.full
            J = jacs(x)
            how = "grouped" if jacs.kind == "grouped" else \
                ("full" if jacs.full > full else "Broyden")
            rms = float(np.sqrt(np.mean(ev.residuals([x])[0] ** 2)))
            log(f"[calibrate] Jacobian {it['n']} ({how}): RMS {np.degrees(rms):.4f} deg, "
                f"{ev.runs} runs, {time.perf_counter() - t0:.0f} s")
            return J
        return least_squares(ev.fun, x0, jac=jac, bounds=(pset.lo, pset.hi),
                             x_scale=pset.scale, method="trf", max_nfev=max_nfev,
                             xtol=1e-3, ftol=1e-4, gtol=1e-8)

    # a grouped fit: grouped Jacobians to its own end point, then the full-Jacobian fit from
    # there (calib/jacobian.py: the grouped one's optimum is not the full one's where the
    # hull couples the arms; its first Jacobian is the full one at the grouped end point)
    stages = [Jacobians(ev, "grouped")] if jacobian == "grouped" else []
    stages.append(Jacobians(ev, "fd" if jacobian == "grouped" else jacobian, every))
    x, nfev, ends = pset.x0, 0, []
    for jacs in stages:
        res = solve(x, jacs, max_nfev)
        x, nfev = res.x, nfev + int(res.nfev)
        ends.append(res.x)
    runs = ev.runs
    J = ev.jac(x)                # full, for the intervals (cached when the last one was here)
    r = ev.fun(x)
    blocks = ev.blocks(r)
    sig, half, ok, reason, corr, sv, sens, s = uncertainty(J, r, pset.scale, pset.resolution,
                                                           pset.names, blocks)
    with np.errstate(invalid="ignore"):
        offset = float(np.max(np.abs(ends[0] - x)[ok] / sig[ok])) \
            if jacobian == "grouped" and ok.any() else float("nan")
    return Fit(pset.names, pset.x0, x, sig, half, ok, reason, corr, sv, sens, s,
               serial_inflation(blocks)[1],
               float(np.sqrt(np.mean(r0 ** 2))), float(np.sqrt(np.mean(r ** 2))), r.size,
               nfev, ev.runs, time.perf_counter() - t0, res.message, ev.cpu_s,
               ev.simulated_s, stages[-1].full + int(ev.runs > runs), stages[-1].updates,
               stages[0].grouped, ends[0] if jacobian == "grouped" else None, offset)


def calibrated_x(pset: ParamSet, fit: Fit):
    """The values written to the calibrated vehicle: the estimate where identifiable, the
    start value elsewhere (the data say nothing about it)."""
    return np.where(fit.identifiable, fit.x, pset.x0)
