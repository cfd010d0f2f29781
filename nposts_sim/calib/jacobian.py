"""The optimiser's Jacobians: full forward differences at every iterate ("fd", the default),
rank-one (Broyden) updates between full ones ("broyden"), or grouped (coloured,
Curtis-Powell-Reid) forward differences that read each arm's own columns ("grouped").

Broyden's update from the last iterate (x0, r0, J0) to the accepted x with residuals r:
    J = J0 + (r - r0 - J0 dx) dx^T / (dx^T dx),  dx = x - x0
costs no model run (r(x) is already evaluated). A full finite-difference Jacobian (n model
runs) is taken instead at the first iterate, every `every`-th iterate, and after a rejected
step (the optimiser evaluated a point other than the one it accepted since the last
Jacobian: the model left the linear picture).

Grouped: a per-wheel parameter is taken to act on its own wheel's arm only (the residual rows
of that arm), a global one on every row. Parameters whose rows are disjoint (one of each wheel)
are perturbed together in one model run (`colour`: greedy, in the parameters' order), and
column j is read on parameter j's rows only:
    J_g[i, j] = (r_i(x + sum_{k in G(j)} h_k e_k) - r_i(x)) / h_j    for i in rows(j), else 0.
A 4 kinds x 12 wheels Jacobian costs 4 runs instead of 48. What it neglects: the off-arm
entries of each column (a wheel's parameter moves the other arms through the hull), and it
adds to each entry the same-group wheels' effect on that arm (J_g[i, j] = sum_{k in G(j)}
J[i, k] h_k / h_j to first order). On a problem without that coupling it equals the full
forward-difference Jacobian exactly (test/calib/test_grouped_jacobian.py); on the rig the
coupling is measured (`coupling`, benchmarks/bench_calibration.py, docs/calibration.md).
Measured: that coupling is not weak on the reference rig (the wheels stand on the posts, so
an arm's angle follows the hull's pose, which every wheel's parameters move): most of a
column lies off its arm. A grouped fit is therefore a first stage only; the full-Jacobian fit
continues from its end point (calib/fit.py), and the intervals are a full Jacobian's.
"""
from __future__ import annotations

import numpy as np

from nposts_sim.errors import InputError

KINDS = ("fd", "broyden", "grouped")


def colour(param_arm):
    """Groups (lists of parameter indices) of parameters with disjoint rows: param_arm[j] is
    parameter j's arm index, or -1 for a global parameter (every row: a group of its own)."""
    groups, arms = [], []
    for j, a in enumerate(param_arm):
        a = int(a)
        for g, used in zip(groups, arms):
            if a >= 0 and -1 not in used and a not in used:
                g.append(j)
                used.add(a)
                break
        else:
            groups.append([j])
            arms.append({a})
    return groups


def grouped(residuals, x, h, param_arm, row_arm):
    """The grouped forward-difference Jacobian (m, n) at x with steps h (n,); residuals(list of
    x) -> list of r (m,), evaluated all at once; row_arm (m,): each residual row's arm."""
    x, h = np.asarray(x, float), np.asarray(h, float)
    groups = colour(param_arm)
    pts = [x]
    for g in groups:
        d = np.zeros_like(x)
        d[g] = h[g]
        pts.append(x + d)
    rs = residuals(pts)
    J = np.zeros((rs[0].size, x.size))
    for g, r in zip(groups, rs[1:]):
        dr = r - rs[0]
        for j in g:
            rows = slice(None) if param_arm[j] < 0 else (row_arm == param_arm[j])
            J[rows, j] = dr[rows] / h[j]
    return J


def coupling(J_full, J_grouped, param_arm, row_arm):
    """What the grouped Jacobian misses, per column j, against the full one at the same point:
    (off-arm share |J_full[off rows, j]| / |J_full[:, j]|, the entries the grouped one sets to
    zero; own-arm error |J_g - J_full| / |J_full| on column j's rows, the same-group wheels'
    effect on that arm; total |J_g - J_full| / |J_full| over the column). Global columns are
    read on every row: both shares are those of the whole column."""
    n = J_full.shape[1]
    off, own, tot = np.zeros(n), np.zeros(n), np.zeros(n)
    for j in range(n):
        f, g = J_full[:, j], J_grouped[:, j]
        nf = np.linalg.norm(f)
        rows = np.ones(f.size, bool) if param_arm[j] < 0 else (row_arm == param_arm[j])
        with np.errstate(divide="ignore", invalid="ignore"):
            off[j] = np.linalg.norm(f[~rows]) / nf
            own[j] = np.linalg.norm(g[rows] - f[rows]) / np.linalg.norm(f[rows])
            tot[j] = np.linalg.norm(g - f) / nf
    return off, own, tot


class Jacobians:
    """jac(x) for scipy's least_squares over an Evaluator; counts full ones, grouped ones and
    updates."""

    def __init__(self, ev, kind="fd", every=3):
        if kind not in KINDS:
            raise InputError(f"--jacobian: {kind!r} is not one of {', '.join(KINDS)}")
        if int(every) < 1:
            raise InputError(f"--jacobian-every: {every} must be at least 1")
        self.ev, self.kind, self.every = ev, kind, int(every)
        self.full = self.updates = self.grouped = 0
        self._last = None
        self._since = 0
        self._mark = 0

    def __call__(self, x):
        x = np.asarray(x, float)
        if self.kind == "grouped":
            self.grouped += 1
            return self.ev.grouped_jac(x)
        seen = self.ev.points[self._mark:]
        rejected = any(p != x.tobytes() for p in seen)
        r = self.ev.fun(x)
        J = None
        if self.kind == "broyden" and self._last is not None and not rejected \
                and self._since + 1 < self.every:
            x0, r0, J0 = self._last
            dx = x - x0
            if dx @ dx > 0:
                J = J0 + np.outer(r - r0 - J0 @ dx, dx) / (dx @ dx)
                self.updates += 1
                self._since += 1
        if J is None:
            J = self.ev.jac(x)
            self.full += 1
            self._since = 0
        self._last = (x, r, J)
        self._mark = len(self.ev.points)
        return J
