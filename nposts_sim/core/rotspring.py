"""Rotational spring-damper-friction-stop between two bodies about a joint axis.

theta: rotation of b2 relative to b1 about axis a (fixed in b1), theta = th0 when the
reference vector u2 (in b2) lies along u1 (in b1); rate = (w2 - w1) . a in the world.
Moment M (N m, positive drives theta up), applied +M a to b2 and -M a to b1:
  M = T(theta)                 tabulated nonlinear torque (end-slope extrapolation)
    - sign(rate) D(|rate|)     tabulated damping (odd); linearly implicit if dimp > 0:
                               D / (1 + dt D'/dimp) (backward Euler on the local inertia)
    + M_f                      asperity friction (section 4.2): anchor spring k_f
                               (theta_anchor - theta) plus approximate Coulomb
                               -m_f sat(rate / v_s), total capped at +-m_f by moving the anchor
    + M_stop                   penalty stops past lo / hi: stiffness + damping, never pulling.
Energy: -integral T, 0.5 k_f (theta - anchor)^2, 0.5 k_s pen^2; dissipated: damping, stop
damping, the Coulomb part and the spring work during anchor slip (returned separately).
"""
import numpy as np
from numba import njit

from .config import JIT, JIT_INLINE
from .rotation import apply_moment, omega_world, to_world
from .tables import table_eval, table_integral


@njit(**JIT_INLINE)
def joint_angle(b1, b2, a1, u1, u2, th0, e, R, w):
    """(theta, rate, axis in world) of rotational element e."""
    a0, a1_, a2 = to_world(R, b1, a1[e, 0], a1[e, 1], a1[e, 2])
    p0, p1, p2 = to_world(R, b1, u1[e, 0], u1[e, 1], u1[e, 2])
    q0, q1, q2 = to_world(R, b2, u2[e, 0], u2[e, 1], u2[e, 2])
    qa = q0 * a0 + q1 * a1_ + q2 * a2
    q0 = q0 - qa * a0
    q1 = q1 - qa * a1_
    q2 = q2 - qa * a2
    sn = (p1 * q2 - p2 * q1) * a0 + (p2 * q0 - p0 * q2) * a1_ + (p0 * q1 - p1 * q0) * a2
    cs = p0 * q0 + p1 * q1 + p2 * q2
    theta = th0[e] + np.arctan2(sn, cs)
    w10, w11, w12 = omega_world(R, w, b1)
    w20, w21, w22 = omega_world(R, w, b2)
    rate = (w20 - w10) * a0 + (w21 - w11) * a1_ + (w22 - w12) * a2
    return theta, rate, a0, a1_, a2


@njit(**JIT)
def rotspring_forces(b1s, b2s, a1, u1, u2, th0, kx, ky, kc, kn, dx, dy, dn, dimp,
                     fm_, fk_, fvs_, lo, hi, sk, sc, damping, friction, stops, dt,
                     R, w, T, anchor, out, corrector):
    """Returns (potential energy, dissipated power, slip work of this pass)."""
    epot = 0.0
    pdiss = 0.0
    slip = 0.0
    for e in range(b1s.shape[0]):
        b1 = b1s[e]
        b2 = b2s[e]
        theta, rate, a0, a1_, a2 = joint_angle(b1, b2, a1, u1, u2, th0, e, R, w)
        n = kn[e]
        mom = 0.0
        if n >= 2:
            tq, _ = table_eval(kx, ky, e, n, theta)
            mom += tq
            epot -= table_integral(kx, ky, kc, e, n, theta)
        if damping and dn[e] >= 2:
            d, slope = table_eval(dx, dy, e, dn[e], abs(rate))
            if dimp[e] > 0.0:
                d = d / (1.0 + dt * abs(slope) / dimp[e])
            md = -d if rate > 0.0 else d
            mom += md
            pdiss -= md * rate
        mf = 0.0
        if friction and fm_[e] > 0.0:
            fm = fm_[e]
            fk = fk_[e]
            an = anchor[e]
            mc = -fm * max(-1.0, min(1.0, rate / fvs_[e]))
            ms = fk * (an - theta)
            if ms + mc > fm:
                ms = fm - mc
            elif ms + mc < -fm:
                ms = -fm - mc
            new_anchor = theta + ms / fk
            mf = ms + mc
            mom += mf
            epot += 0.5 * ms * ms / fk
            pdiss -= mc * rate
            if corrector:
                slip += abs(ms) * abs(new_anchor - an)  # spring work lost while slipping
                anchor[e] = new_anchor
        if stops:
            if theta > hi[e]:
                pen = theta - hi[e]
                ms = min(0.0, -sk[e] * pen - sc[e] * rate)
                mom += ms
                epot += 0.5 * sk[e] * pen * pen
                pdiss -= (ms + sk[e] * pen) * rate
            elif theta < lo[e]:
                pen = lo[e] - theta
                ms = max(0.0, sk[e] * pen - sc[e] * rate)
                mom += ms
                epot += 0.5 * sk[e] * pen * pen
                pdiss -= (ms - sk[e] * pen) * rate
        apply_moment(R, T, b2, mom * a0, mom * a1_, mom * a2)
        apply_moment(R, T, b1, -mom * a0, -mom * a1_, -mom * a2)
        if corrector:
            out[e, 0] = theta
            out[e, 1] = rate
            out[e, 2] = mom
            out[e, 3] = mf
    return epot, pdiss, slip
