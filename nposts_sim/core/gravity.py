"""Gravity: F = m g on every body; potential -m g.x."""
from numba import njit

from .config import JIT_INLINE


@njit(**JIT_INLINE)
def gravity_forces(mass, g, F):
    for b in range(mass.shape[0]):
        F[b, 0] += mass[b] * g[0]
        F[b, 1] += mass[b] * g[1]
        F[b, 2] += mass[b] * g[2]


@njit(**JIT_INLINE)
def gravity_energy(mass, g, x):
    e = 0.0
    for b in range(mass.shape[0]):
        e -= mass[b] * (g[0] * x[b, 0] + g[1] * x[b, 1] + g[2] * x[b, 2])
    return e
