"""Rotational spring-damper-friction-stop between two bodies about a joint axis.

theta: rotation of b2 relative to b1 about axis a (fixed in b1), theta = th0 when the
reference vector u2 (in b2) lies along u1 (in b1); rate = (w2 - w1) . a in the world.
Moment M (N m, positive drives theta up), applied +M a to b2 and -M a to b1:
  M = T(theta)                 tabulated nonlinear torque (end-slope extrapolation)
    - sign(rate) D(|rate|)     tabulated damping (odd), explicit or linearly implicit (below)
    + M_f                      asperity friction (section 4.2): anchor spring k_f
                               (theta_anchor - theta) plus approximate Coulomb
                               -m_f sat(rate / v_s), total capped at +-m_f by moving the anchor
    + M_stop                   penalty stops past lo / hi: stiffness + damping, never pulling.
Implicit damping (rotdamper_forces, after every other force of the pass): with the relative
angular acceleration alpha_e that all other forces give, the inertia I_e of the relative
rotation (1/I_e = a.(I1^-1 + I2^-1).a) and the damping slope c = dD/d|rate| (+ stop damping),
one backward-Euler step h = dt of the relative DOF gives
  M_d = M_n - c D,   D = h (alpha_e + M_n / I_e) / (1 + h c / I_e),   M_n = M_d(rate now):
exact in quasi-steady motion (D = 0), and the damper locks the relative rotation (M_d =
-I_e alpha_e) where an explicit damper of that slope would need dt < 2 I_e / c.
Energy: -integral T, 0.5 k_f (theta - anchor)^2, 0.5 k_s pen^2; dissipated: damping, stop
damping, the Coulomb part and the spring work during anchor slip (returned separately).
"""
import numpy as np
from numba import njit

from .config import JIT, JIT_INLINE
from .rotation import apply_moment, omega_world, to_body, to_world, torque_residual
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
def rotspring_forces(b1s, b2s, a1, u1, u2, th0, kx, ky, kc, kn,
                     fm_, fk_, fvs_, lo, hi, sk, friction, stops,
                     R, w, T, anchor, out, tmp, corrector):
    """Torque table, friction and stop springs. Returns (potential energy, dissipated power,
    slip work of this pass). Damping (table and stops) is applied by rotdamper_forces."""
    epot = 0.0
    pdiss = 0.0
    slip = 0.0
    for e in range(b1s.shape[0]):
        b1 = b1s[e]
        b2 = b2s[e]
        theta, rate, a0, a1_, a2 = joint_angle(b1, b2, a1, u1, u2, th0, e, R, w)
        tmp[e, 0] = theta
        tmp[e, 1] = rate
        tmp[e, 2] = a0
        tmp[e, 3] = a1_
        tmp[e, 4] = a2
        n = kn[e]
        mom = 0.0
        if n >= 2:
            tq, _ = table_eval(kx, ky, e, n, theta)
            mom += tq
            epot -= table_integral(kx, ky, kc, e, n, theta)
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
                mom -= sk[e] * pen
                epot += 0.5 * sk[e] * pen * pen
            elif theta < lo[e]:
                pen = lo[e] - theta
                mom += sk[e] * pen
                epot += 0.5 * sk[e] * pen * pen
        apply_moment(R, T, b2, mom * a0, mom * a1_, mom * a2)
        apply_moment(R, T, b1, -mom * a0, -mom * a1_, -mom * a2)
        if corrector:
            out[e, 0] = theta
            out[e, 1] = rate
            out[e, 2] = mom
            out[e, 3] = mf
    return epot, pdiss, slip


@njit(**JIT)
def rotdamper_forces(b1s, b2s, dx, dy, dn, implicit, lo, hi, sk, sc,
                     damping, stops, free, Ii, I, dt, R, w, T, out, tmp, corrector):
    """Damping of every rotational element (table + stop damping). Runs after all other
    forces of the pass, reading the angle, rate and axis rotspring_forces left in tmp.
    Returns the dissipated power."""
    pdiss = 0.0
    for e in range(b1s.shape[0]):
        b1 = b1s[e]
        b2 = b2s[e]
        theta = tmp[e, 0]
        rate = tmp[e, 1]
        a0 = tmp[e, 2]
        a1_ = tmp[e, 3]
        a2 = tmp[e, 4]
        mn = 0.0
        c = 0.0
        if damping and dn[e] >= 2:
            d, slope = table_eval(dx, dy, e, dn[e], abs(rate))
            mn = -d if rate > 0.0 else d
            c = abs(slope)
        spring = 0.0
        past = 0
        if stops:
            if theta > hi[e]:
                past = 1
                spring = -sk[e] * (theta - hi[e])
            elif theta < lo[e]:
                past = -1
                spring = sk[e] * (lo[e] - theta)
            if past != 0:
                mn -= sc[e] * rate
                c += sc[e]
        if c == 0.0 and mn == 0.0:
            continue
        md = mn
        if implicit[e] == 1:
            alpha, inv_ie = _relative_accel(b1, b2, a0, a1_, a2, free, Ii, I, R, w, T)
            if inv_ie > 0.0:
                h = dt
                delta = h * (alpha + mn * inv_ie) / (1.0 + h * c * inv_ie)
                md = mn - c * delta
                if md * rate > 0.0:
                    # a damper may push along the current motion only while the relative
                    # rotation is inside the table's first (stiction-like) segment, and by no
                    # more than that segment's moment; elsewhere it must only dissipate
                    if dn[e] >= 2 and abs(rate) <= dx[e, 1]:
                        md = max(-dy[e, 1], min(dy[e, 1], md))
                    else:
                        md = 0.0
        if past == 1 and spring + md > 0.0:     # a stop never pulls
            md = -spring
        elif past == -1 and spring + md < 0.0:
            md = -spring
        pdiss -= md * rate
        apply_moment(R, T, b2, md * a0, md * a1_, md * a2)
        apply_moment(R, T, b1, -md * a0, -md * a1_, -md * a2)
        if corrector:
            out[e, 2] += md
    return pdiss


@njit(**JIT_INLINE)
def _relative_accel(b1, b2, a0, a1_, a2, free, Ii, I, R, w, T):
    """a.(alpha2 - alpha1) from the current torques, and 1/I_e = a.(I1^-1 + I2^-1).a."""
    alpha = 0.0
    inv_ie = 0.0
    for b, sgn in ((b2, 1.0), (b1, -1.0)):
        if free[b] == 0:
            continue
        # axis and torque residual in the body frame
        ab0, ab1, ab2 = to_body(R, b, a0, a1_, a2)
        r0, r1, r2 = torque_residual(I, w, T, b)
        q0 = Ii[b, 0, 0] * ab0 + Ii[b, 0, 1] * ab1 + Ii[b, 0, 2] * ab2
        q1 = Ii[b, 1, 0] * ab0 + Ii[b, 1, 1] * ab1 + Ii[b, 1, 2] * ab2
        q2 = Ii[b, 2, 0] * ab0 + Ii[b, 2, 1] * ab1 + Ii[b, 2, 2] * ab2
        alpha += sgn * (q0 * r0 + q1 * r1 + q2 * r2)    # a.Ii.r (Ii symmetric)
        inv_ie += q0 * ab0 + q1 * ab1 + q2 * ab2
    return alpha, inv_ie
