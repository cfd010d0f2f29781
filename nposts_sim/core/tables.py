"""Piecewise-linear tables with end-slope extrapolation, and their exact integral."""
import numpy as np
from numba import njit

from .config import JIT_INLINE


@njit(**JIT_INLINE)
def _segment(xs, e, n, x):
    """Index i of the segment [xs[e,i], xs[e,i+1]] used for x (end segments extrapolate)."""
    if n == 2 or x <= xs[e, 1]:
        return 0
    if x >= xs[e, n - 2]:
        return n - 2
    lo = 1
    hi = n - 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[e, mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(**JIT_INLINE)
def table_eval(xs, ys, e, n, x):
    """(y, dy/dx) of the linear interpolant through row e of (xs, ys) (first n entries)."""
    i = _segment(xs, e, n, x)
    slope = (ys[e, i + 1] - ys[e, i]) / (xs[e, i + 1] - xs[e, i])
    return ys[e, i] + slope * (x - xs[e, i]), slope


@njit(**JIT_INLINE)
def table_integral(xs, ys, cs, e, n, x):
    """Integral of row e's interpolant from xs[e,0] to x; cs[e,i] = integral up to xs[e,i]."""
    i = _segment(xs, e, n, x)
    slope = (ys[e, i + 1] - ys[e, i]) / (xs[e, i + 1] - xs[e, i])
    d = x - xs[e, i]
    return cs[e, i] + ys[e, i] * d + 0.5 * slope * d * d


def cumulative_integral(xs, ys):
    """cs for table_integral (numpy, build time)."""
    cs = np.zeros_like(xs)
    cs[1:] = np.cumsum(0.5 * (ys[1:] + ys[:-1]) * np.diff(xs))
    return cs
