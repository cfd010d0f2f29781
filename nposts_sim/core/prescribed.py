"""Prescribed motion constraints (step 2b.iv): set position/velocity of driven bodies.

A driven body translates along a world axis, x = base + s axis, and keeps its orientation.
Reaction: the load the driven body carries from the rest of the model along the axis
(load-cell force, positive pushing up on the model) and the actuator power it takes.
"""
from numba import njit

from .config import JIT_INLINE


@njit(**JIT_INLINE)
def apply_prescribed(pr_body, pr_axis, pr_base, mass, g, drive, kf, ke,
                     x, v, a0, R, Rl, w, F, pr_s, pr_f, corrector):
    """Set driven bodies to drive[ke] (npr,3: s, s_dot, s_ddot at the end of the step).

    Returns the actuator power at the time the pass's forces were evaluated (row kf: the
    step start in the predictor, the step end in the corrector)."""
    power = actuator_power(pr_body, pr_axis, mass, drive, kf, F)
    for p in range(pr_body.shape[0]):
        b = pr_body[p]
        sp = drive[ke, p, 0]
        sv = drive[ke, p, 1]
        sa = drive[ke, p, 2]
        fa = F[b, 0] * pr_axis[p, 0] + F[b, 1] * pr_axis[p, 1] + F[b, 2] * pr_axis[p, 2]
        fg = mass[b] * (g[0] * pr_axis[p, 0] + g[1] * pr_axis[p, 1] + g[2] * pr_axis[p, 2])
        for i in range(3):
            x[b, i] = pr_base[p, i] + sp * pr_axis[p, i]
            v[b, i] = sv * pr_axis[p, i]
            a0[b, i] = sa * pr_axis[p, i]
            w[b, i] = 0.0
            for j in range(3):
                R[b, i, j] = Rl[b, i, j]
        if corrector:
            pr_s[p, 0] = sp
            pr_s[p, 1] = sv
            pr_s[p, 2] = sa
            pr_f[p] = -(fa - fg)
    return power


@njit(**JIT_INLINE)
def actuator_power(pr_body, pr_axis, mass, drive, kf, F):
    """Power the actuators put in: (m s'' - F.axis) s' with the forces F of this pass."""
    power = 0.0
    for p in range(pr_body.shape[0]):
        b = pr_body[p]
        fa = F[b, 0] * pr_axis[p, 0] + F[b, 1] * pr_axis[p, 1] + F[b, 2] * pr_axis[p, 2]
        power += (mass[b] * drive[kf, p, 2] - fa) * drive[kf, p, 1]
    return power
