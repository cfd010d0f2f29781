"""Trapezoidal integration of the semi-discrete equations of motion (eq 1-5).

Predictor pass (0): accelerations from the forces at the last state, a0;
  v = v_l + dt a0,                x = x_l + dt/2 (v + v_l)
Corrector pass (1): accelerations from the forces at the predicted state, a;
  v = v_l + dt/2 (a0 + a),        x = x_l + dt/2 (v + v_l)              [3a, 3b]
Rotation, body frame: I dw = T - w x (I w)                                [2]
  w = w_l + dt/2 (dw0 + dw), dtheta = dt/2 (w + w_l), R = R_l R(dtheta)   [4a, 4b, 5]
Kernels take plain arrays: see config.py on why tuples are not passed down.
"""
from numba import njit

from .config import JIT_INLINE
from .rotation import incremental_rotation, torque_residual


@njit(**JIT_INLINE)
def save_last(x, v, R, w, xl, vl, Rl, wl):
    """Step 2a: last-step values := current values."""
    for b in range(x.shape[0]):
        for i in range(3):
            xl[b, i] = x[b, i]
            vl[b, i] = v[b, i]
            wl[b, i] = w[b, i]
            for j in range(3):
                Rl[b, i, j] = R[b, i, j]


@njit(**JIT_INLINE)
def integrate_pass(inv_mass, I, Ii, rigid, free, dt, x, v, a0, R, w, dw0,
                   xl, vl, Rl, wl, F, T, Rinc, corrector):
    h = 0.5 * dt
    for b in range(inv_mass.shape[0]):
        if free[b] == 0:
            continue
        im = inv_mass[b]
        for i in range(3):
            a = F[b, i] * im
            if corrector:
                vn = vl[b, i] + h * (a0[b, i] + a)
            else:
                a0[b, i] = a
                vn = vl[b, i] + dt * a
            x[b, i] = xl[b, i] + h * (vn + vl[b, i])
            v[b, i] = vn
        if rigid[b] == 0:
            continue
        r0, r1, r2 = torque_residual(I, w, T, b)
        d0 = Ii[b, 0, 0] * r0 + Ii[b, 0, 1] * r1 + Ii[b, 0, 2] * r2
        d1 = Ii[b, 1, 0] * r0 + Ii[b, 1, 1] * r1 + Ii[b, 1, 2] * r2
        d2 = Ii[b, 2, 0] * r0 + Ii[b, 2, 1] * r1 + Ii[b, 2, 2] * r2
        if corrector:
            n0 = wl[b, 0] + h * (dw0[b, 0] + d0)
            n1 = wl[b, 1] + h * (dw0[b, 1] + d1)
            n2 = wl[b, 2] + h * (dw0[b, 2] + d2)
        else:
            dw0[b, 0] = d0
            dw0[b, 1] = d1
            dw0[b, 2] = d2
            n0 = wl[b, 0] + dt * d0
            n1 = wl[b, 1] + dt * d1
            n2 = wl[b, 2] + dt * d2
        incremental_rotation(h * (n0 + wl[b, 0]), h * (n1 + wl[b, 1]), h * (n2 + wl[b, 2]), Rinc)
        for i in range(3):
            for j in range(3):
                R[b, i, j] = Rl[b, i, 0] * Rinc[0, j] + Rl[b, i, 1] * Rinc[1, j] + Rl[b, i, 2] * Rinc[2, j]
        w[b, 0] = n0
        w[b, 1] = n1
        w[b, 2] = n2
