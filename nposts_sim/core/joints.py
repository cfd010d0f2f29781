"""Penalty joints built from pin primitives [28-32].

A pin makes point r1 of body b1 coincide with point r2 of body b2: f = -(k v + c v_dot),
v = x_c1 - x_c2 (eq 30-32, written in vector form), applied to b1 and the opposite to b2 and
transferred to the body centres as force + moment. With a nonzero axis (fixed in b1) only the
components perpendicular to the axis are penalised (line constraint). Joints compose pins:
spherical = 1 pin; revolute = 2 pins along the axis (paper section 5.2); cylindrical = 2 line
pins along the axis; prismatic = 3 line pins (2 on the axis, 1 off it); fixed = 3 pins.
Energy 0.5 k |v|^2, dissipated power c |v_dot|^2.
"""
import numpy as np
from numba import njit

from .config import JIT_INLINE
from .rotation import apply_force, point_state, to_world


@njit(**JIT_INLINE)
def pin_forces(b1s, b2s, r1, r2, axis, ks, cs, x, R, v, w, F, T, gap, corrector):
    """Model: pin_* arrays; state: x R v w F T; gap (npin,) written by the corrector."""
    epot = 0.0
    pdiss = 0.0
    for j in range(b1s.shape[0]):
        b1 = b1s[j]
        b2 = b2s[j]
        r1x, r1y, r1z = r1[j, 0], r1[j, 1], r1[j, 2]
        r2x, r2y, r2z = r2[j, 0], r2[j, 1], r2[j, 2]
        p1x, p1y, p1z, v1x, v1y, v1z = point_state(x, R, v, w, b1, r1x, r1y, r1z)
        p2x, p2y, p2z, v2x, v2y, v2z = point_state(x, R, v, w, b2, r2x, r2y, r2z)
        dx, dy, dz = p1x - p2x, p1y - p2y, p1z - p2z
        ex, ey, ez = v1x - v2x, v1y - v2y, v1z - v2z
        q0, q1, q2 = axis[j, 0], axis[j, 1], axis[j, 2]
        if q0 != 0.0 or q1 != 0.0 or q2 != 0.0:
            a0, a1, a2 = to_world(R, b1, q0, q1, q2)
            dp = dx * a0 + dy * a1 + dz * a2
            dx, dy, dz = dx - dp * a0, dy - dp * a1, dz - dp * a2
            ep = ex * a0 + ey * a1 + ez * a2
            ex, ey, ez = ex - ep * a0, ey - ep * a1, ez - ep * a2
        k = ks[j]
        c = cs[j]
        fx, fy, fz = -(k * dx + c * ex), -(k * dy + c * ey), -(k * dz + c * ez)
        apply_force(R, F, T, b1, r1x, r1y, r1z, fx, fy, fz)
        apply_force(R, F, T, b2, r2x, r2y, r2z, -fx, -fy, -fz)
        g2 = dx * dx + dy * dy + dz * dz
        epot += 0.5 * k * g2
        pdiss += c * (ex * ex + ey * ey + ez * ez)
        if corrector:
            gap[j] = np.sqrt(g2)
    return epot, pdiss
