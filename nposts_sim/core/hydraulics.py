"""Servo-hydraulic posts (effect "hydraulics"): servo loop, valve, oil column, piston (numba).

Per hydraulic post i (a prescribed body translating along its axis), state y[i]:
  s, v        piston + platen displacement (m, from mid-stroke) and velocity along the axis
  pa, pb      chamber pressures (Pa, absolute); chamber a lifts (area A below the piston)
  xv, xvd     normalised spool position (|xv| <= 1) and its rate (second-order valve)
  I           integral of the displacement error (m s)
  z           derivative filter state (m): Kd (e - z) / td is the filtered Kd de/dt
  L           low-pass of delta-P (Pa): delta-P high-passed = (pa - pb) - L
Equations (docs/hydraulics.md):
  u   = sat(Kp e + Ki I + Kd (e - z)/td + Kff r' - Kdp dp_hp)      (displacement level)
  xv'' = wv^2 (u - xv) - 2 zv wv xv'  (or xv' = wv (u - xv)),  |xv| <= 1
  Qa = Kv xv f(ps - pa) (xv > 0) | Kv xv f(pa - pr) (xv < 0),  f(d) = sqrt(max(d, 0)),
  Qb = -Kv xv f(pb - pr) (xv > 0) | -Kv xv f(ps - pb) (xv < 0),  laminar below d_t
  pa' = beta / (Va0 + A s) (Qa - CL (pa - pb) - Gd (pa - pr) - A v)
  pb' = beta / (Vb0 - A s) (Qb + CL (pa - pb) - Gd (pb - pr) + A v)
  Gd = Gdump clip((ps_nom - ps) / (ps_nom - pr), 0, 1): pilot-operated dump, open without supply
  M v' = A (pa - pb) - c v + F_cushion + F_load + m_piston g_axis
F_load = F[post].axis from this pass's element forces (includes the post body's own gravity).
The station's supply pressure ps follows its target with a time constant; when the station is
off or tripped the target is the return pressure and the valve command is zero.

Each pass integrates over the main step with nsub classical RK4 substeps: the predictor from
the committed state with the step-start load, the corrector again from the same saved state
with the load interpolated start -> end (its result is the committed state). Interlocks are
checked after every substep. Kernels take plain arrays (config.py).
"""
from collections import namedtuple
import math

import numpy as np
from numba import njit

from .config import JIT_INLINE

# per-actuator parameters (HydModel.p columns)
(HP_A, HP_VA0, HP_VB0, HP_BETA, HP_KV, HP_CL, HP_CVIS, HP_MASS, HP_MPIST, HP_SCUSH, HP_KCUSH,
 HP_CCUSH, HP_WV, HP_ZV, HP_ORDER, HP_KP, HP_KI, HP_KD, HP_TD, HP_KFF, HP_KDP, HP_TDP, HP_SLIM,
 HP_ELIM, HP_GDUMP, HP_DPT, HP_PMAX, HP_GAX, HP_ILIM) = range(29)
NHP = 29
# station parameters (HydModel.sp)
SP_PS, SP_PR, SP_TAU, SP_PLOSS, SP_NSUB = range(5)
NSP = 5
# actuator state (HydState.y columns)
Y_S, Y_V, Y_PA, Y_PB, Y_XV, Y_XVD, Y_I, Y_Z, Y_L = range(9)
NY = 9
# actuator outputs (HydState.out columns): acceleration, valve command, load, setpoint, setpoint
# rate, error (all at the committed step end)
O_A, O_U, O_F, O_R, O_RD, O_E = range(6)
NO = 6
# station state (HydState.st)
(ST_PS, ST_PS_CMD, ST_MODE, ST_LEVEL, ST_ESTOP, ST_TRIP, ST_TRIP_POST, ST_TRIP_T,
 ST_SUBSTEPS) = range(9)
NST = 9
# modes (ST_MODE); the valve loop is live in STARTING / RUNNING / STOPPING
OFF, STARTING, RUNNING, STOPPING, TRIPPED = range(5)
MODE_NAMES = ("off", "starting", "running", "stopping", "tripped")
# command levels (ST_LEVEL)
LEVEL_DISPLACEMENT, LEVEL_VALVE = 0, 1
# trip codes (ST_TRIP)
TRIP_NONE, TRIP_DISPLACEMENT, TRIP_ERROR, TRIP_PRESSURE, TRIP_ESTOP = range(5)
TRIP_NAMES = ("", "displacement limit", "following-error limit", "supply pressure loss",
              "e-stop")

HydModel = namedtuple("HydModel", [
    "pr",      # (nh,) int64 prescribed-motion index of each hydraulic post
    "body",    # (nh,) int64 body index
    "p",       # (nh,NHP) float64 actuator parameters, see HP_*
    "sp",      # (NSP,) float64 station parameters, see SP_*
    "is_hyd",  # (npr,) int64 1 where the prescribed motion comes from the hydraulics
])
HydState = namedtuple("HydState", [
    "y",       # (nh,NY) committed actuator state
    "y0",      # (nh,NY) saved step-start state (the corrector restarts from it)
    "out",     # (nh,NO) outputs at the step end
    "f0",      # (nh,) N axis load at the step start (predictor's forces)
    "st",      # (NST,) station state, see ST_*
    "st0",     # (NST,) saved step-start station state
    "mot",     # (2,npr,3) s, s', s'' of every prescribed body at step start / end
    "k",       # (4,NY) RK4 stage scratch
])


def empty_hydraulics():
    """(HydModel, HydState) with no actuators, dtypes/ndims as a real one (no recompilation)."""
    i0 = lambda *sh: np.zeros(sh, np.int64)  # noqa: E731
    f0 = lambda *sh: np.zeros(sh)  # noqa: E731
    return (HydModel(pr=i0(0), body=i0(0), p=f0(0, NHP), sp=f0(NSP), is_hyd=i0(0)),
            HydState(y=f0(0, NY), y0=f0(0, NY), out=f0(0, NO), f0=f0(0), st=f0(NST),
                     st0=f0(NST), mot=f0(2, 0, 3), k=f0(4, NY)))


@njit(**JIT_INLINE)
def _flow_root(d, dt_lam):
    """sqrt(max(d, 0)) with a laminar (linear) region below dt_lam (bounded slope at 0)."""
    if d <= 0.0:
        return 0.0
    if d < dt_lam:
        return d / math.sqrt(dt_lam)
    return math.sqrt(d)


@njit(**JIT_INLINE)
def valve_flows(P, i, xv, pa, pb, ps, pr):
    """Flows (m^3/s) into chamber a and into chamber b through the 4-way valve."""
    kv = P[i, HP_KV]
    dl = P[i, HP_DPT]
    if xv >= 0.0:
        qa = kv * xv * _flow_root(ps - pa, dl)
        qb = -kv * xv * _flow_root(pb - pr, dl)
    else:
        qa = kv * xv * _flow_root(pa - pr, dl)
        qb = -kv * xv * _flow_root(ps - pb, dl)
    return qa, qb


@njit(**JIT_INLINE)
def servo_command(P, i, s, pa, pb, I, z, L, r, rd):
    """Unsaturated PIDF + feed-forward - delta-P command (normalised valve units)."""
    e = r - s
    dp = pa - pb
    hp = dp - L if P[i, HP_TDP] > 0.0 else dp
    return (P[i, HP_KP] * e + P[i, HP_KI] * I + P[i, HP_KD] * (e - z) / P[i, HP_TD]
            + P[i, HP_KFF] * rd - P[i, HP_KDP] * hp)


@njit(**JIT_INLINE)
def cushion_force(P, i, s, v):
    """Penalty end cushions beyond +-s_cush (push back only)."""
    sc = P[i, HP_SCUSH]
    f = 0.0
    if s > sc:
        f = -P[i, HP_KCUSH] * (s - sc) - P[i, HP_CCUSH] * v
        if f > 0.0:
            f = 0.0
    elif s < -sc:
        f = -P[i, HP_KCUSH] * (s + sc) - P[i, HP_CCUSH] * v
        if f < 0.0:
            f = 0.0
    return f


@njit(**JIT_INLINE)
def derivatives(P, i, s, v, pa, pb, xv, xvd, I, z, L, ps, pr, r, rd, uin, fl, live, level,
                dump):
    """Time derivatives of the nine actuator states and the valve command u.

    live: the valve loop is on (else u = 0); level 0: u from the servo loop with setpoint r, r';
    level 1: u = uin (raw normalised valve command). dump in [0, 1]: opening of the
    pilot-operated dump valve (closed at nominal supply, open at return pressure)."""
    e = r - s
    gd = P[i, HP_GDUMP] * dump
    if live:
        if level == 0:
            u = servo_command(P, i, s, pa, pb, I, z, L, r, rd)
        else:
            u = uin
    else:
        u = 0.0
    if u > 1.0:
        u = 1.0
    elif u < -1.0:
        u = -1.0
    # integrator: only while the loop runs; conditional anti-windup at +-ILIM valve units
    dI = 0.0
    if live and level == 0:
        ki_i = P[i, HP_KI] * I
        if not ((ki_i >= P[i, HP_ILIM] and e > 0.0) or (ki_i <= -P[i, HP_ILIM] and e < 0.0)):
            dI = e
    dz = (e - z) / P[i, HP_TD]
    dL = (pa - pb - L) / P[i, HP_TDP] if P[i, HP_TDP] > 0.0 else 0.0
    wv = P[i, HP_WV]
    if P[i, HP_ORDER] == 2.0:
        dxv = xvd
        dxvd = wv * wv * (u - xv) - 2.0 * P[i, HP_ZV] * wv * xvd
        if (xv >= 1.0 and dxv > 0.0) or (xv <= -1.0 and dxv < 0.0):
            dxv = 0.0      # spool on its stop
            if (xv >= 1.0 and dxvd > 0.0) or (xv <= -1.0 and dxvd < 0.0):
                dxvd = 0.0
    else:
        dxv = wv * (u - xv)
        dxvd = 0.0
        if (xv >= 1.0 and dxv > 0.0) or (xv <= -1.0 and dxv < 0.0):
            dxv = 0.0
    xs = min(1.0, max(-1.0, xv))
    qa, qb = valve_flows(P, i, xs, pa, pb, ps, pr)
    A = P[i, HP_A]
    ql = P[i, HP_CL] * (pa - pb)
    va = P[i, HP_VA0] + A * s
    vb = P[i, HP_VB0] - A * s
    beta = P[i, HP_BETA]
    dpa = beta / va * (qa - ql - gd * (pa - pr) - A * v)
    dpb = beta / vb * (qb + ql - gd * (pb - pr) + A * v)
    f = (A * (pa - pb) - P[i, HP_CVIS] * v + cushion_force(P, i, s, v) + fl
         + P[i, HP_MPIST] * P[i, HP_GAX])
    dv = f / P[i, HP_MASS]
    return v, dv, dpa, dpb, dxv, dxvd, dI, dz, dL, u


@njit(**JIT_INLINE)
def _clip_state(P, y, i):
    pmax = P[i, HP_PMAX]
    for c in (Y_PA, Y_PB):
        if y[i, c] < 0.0:
            y[i, c] = 0.0
        elif y[i, c] > pmax:
            y[i, c] = pmax
    if y[i, Y_XV] > 1.0:
        y[i, Y_XV] = 1.0
        if y[i, Y_XVD] > 0.0:
            y[i, Y_XVD] = 0.0
    elif y[i, Y_XV] < -1.0:
        y[i, Y_XV] = -1.0
        if y[i, Y_XVD] < 0.0:
            y[i, Y_XVD] = 0.0


@njit(**JIT_INLINE)
def rk4_substep(P, i, y, h, ps, pr, r0, rd0, u0, r1, rd1, u1, f0, f1, live, level, dump, k1):
    """One classical RK4 substep of actuator i over h; inputs linear from (r0, rd0, u0, f0) to
    (r1, rd1, u1, f1). k1: (4, NY) stage scratch. Returns the valve command at the start."""
    s, v, pa, pb = y[i, Y_S], y[i, Y_V], y[i, Y_PA], y[i, Y_PB]
    xv, xvd, I, z, L = y[i, Y_XV], y[i, Y_XVD], y[i, Y_I], y[i, Y_Z], y[i, Y_L]
    rm, rdm, um, fm = 0.5 * (r0 + r1), 0.5 * (rd0 + rd1), 0.5 * (u0 + u1), 0.5 * (f0 + f1)
    u_start = 0.0
    for st in range(4):
        if st == 0:
            c, rr, rrd, uu, ff = 0.0, r0, rd0, u0, f0
        elif st == 3:
            c, rr, rrd, uu, ff = h, r1, rd1, u1, f1
        else:
            c, rr, rrd, uu, ff = 0.5 * h, rm, rdm, um, fm
        if st == 0:
            a = (s, v, pa, pb, xv, xvd, I, z, L)
        else:
            a = (s + c * k1[st - 1, 0], v + c * k1[st - 1, 1], pa + c * k1[st - 1, 2],
                 pb + c * k1[st - 1, 3], xv + c * k1[st - 1, 4], xvd + c * k1[st - 1, 5],
                 I + c * k1[st - 1, 6], z + c * k1[st - 1, 7], L + c * k1[st - 1, 8])
        pa_s = min(max(a[2], 0.0), P[i, HP_PMAX])
        pb_s = min(max(a[3], 0.0), P[i, HP_PMAX])
        d = derivatives(P, i, a[0], a[1], pa_s, pb_s, a[4], a[5], a[6], a[7], a[8], ps, pr,
                        rr, rrd, uu, ff, live, level, dump)
        for j in range(NY):
            k1[st, j] = d[j]
        if st == 0:
            u_start = d[9]
    w = h / 6.0
    for j in range(NY):
        y[i, j] += w * (k1[0, j] + 2.0 * k1[1, j] + 2.0 * k1[2, j] + k1[3, j])
    _clip_state(P, y, i)
    return u_start


@njit(**JIT_INLINE)
def check_interlocks(P, i, y, st, r, t):
    """Trip the station (mode TRIPPED, code, post, time) when actuator i is beyond a limit.
    The e-stop acts whenever the valves are live; the displacement and following-error
    limits are armed while running (starting lifts the posts off their lower cushions,
    beyond the displacement limit, and stopping lets them down there)."""
    mode = st[ST_MODE]
    if not (mode == STARTING or mode == RUNNING or mode == STOPPING):
        return
    code = TRIP_NONE
    if st[ST_ESTOP] != 0.0:
        code = TRIP_ESTOP
    elif mode == RUNNING and abs(y[i, Y_S]) > P[i, HP_SLIM]:
        code = TRIP_DISPLACEMENT
    elif mode == RUNNING and st[ST_LEVEL] == LEVEL_DISPLACEMENT and abs(r - y[i, Y_S]) > P[i, HP_ELIM]:
        code = TRIP_ERROR
    if code != TRIP_NONE:
        st[ST_MODE] = TRIPPED
        st[ST_TRIP] = code
        st[ST_TRIP_POST] = i
        st[ST_TRIP_T] = t


@njit(**JIT_INLINE)
def dump_opening(sp, ps):
    """Pilot-operated dump valve: held shut by the supply pressure, fully open at return."""
    d = (sp[SP_PS] - ps) / (sp[SP_PS] - sp[SP_PR])
    return min(1.0, max(0.0, d))


@njit(**JIT_INLINE)
def check_supply(sp, st, t):
    if st[ST_MODE] == RUNNING and st[ST_PS] < sp[SP_PLOSS]:
        st[ST_MODE] = TRIPPED
        st[ST_TRIP] = TRIP_PRESSURE
        st[ST_TRIP_POST] = -1
        st[ST_TRIP_T] = t


@njit(**JIT_INLINE)
def hydraulics_pass(hpr, hbody, P, sp, is_hyd, y, y0, out, f0, st, st0, mot, pr_axis, F, drive,
                    k, dt, t, corrector, k1):
    """Integrate every actuator over the step [t, t + dt] and fill mot (2, npr, 3) with the
    step-start / step-end motion of every prescribed body (hydraulic: from the actuator;
    ideal: drive rows k, k + 1). Predictor: save state, step-start load; corrector: restart
    from the saved state, load interpolated from the step-start one to this pass's."""
    nh = hpr.shape[0]
    npr = is_hyd.shape[0]
    if not corrector:
        for i in range(nh):
            for j in range(NY):
                y0[i, j] = y[i, j]
        for j in range(NST):
            st0[j] = st[j]
        for p in range(npr):       # step-start rows: ideal from the drive, hydraulic actual
            if is_hyd[p] == 0:
                for c in range(3):
                    mot[0, p, c] = drive[k, p, c]
                    mot[1, p, c] = drive[k + 1, p, c]
        for i in range(nh):
            p = hpr[i]
            mot[0, p, 0] = y[i, Y_S]
            mot[0, p, 1] = y[i, Y_V]
            mot[0, p, 2] = out[i, O_A]
    else:
        for i in range(nh):
            for j in range(NY):
                y[i, j] = y0[i, j]
        for j in range(NST):
            st[j] = st0[j]
    # this pass's axis load on each post
    for i in range(nh):
        b = hbody[i]
        p = hpr[i]
        fa = F[b, 0] * pr_axis[p, 0] + F[b, 1] * pr_axis[p, 1] + F[b, 2] * pr_axis[p, 2]
        if not corrector:
            f0[i] = fa
        out[i, O_F] = fa
    nsub = int(sp[SP_NSUB])
    h = dt / nsub
    pr = sp[SP_PR]
    tau = sp[SP_TAU]
    decay = 1.0 - math.exp(-h / tau)
    level = int(st[ST_LEVEL])
    for n in range(nsub):
        a0 = n / nsub
        a1 = (n + 1) / nsub
        mode = st[ST_MODE]
        live = mode == STARTING or mode == RUNNING or mode == STOPPING
        target = st[ST_PS_CMD] if live else pr
        ps = st[ST_PS]
        dump = dump_opening(sp, ps)
        ts = t + (n + 1) * h
        for i in range(nh):
            p = hpr[i]
            r0 = drive[k, p, 0] + a0 * (drive[k + 1, p, 0] - drive[k, p, 0])
            r1 = drive[k, p, 0] + a1 * (drive[k + 1, p, 0] - drive[k, p, 0])
            rd0 = drive[k, p, 1] + a0 * (drive[k + 1, p, 1] - drive[k, p, 1])
            rd1 = drive[k, p, 1] + a1 * (drive[k + 1, p, 1] - drive[k, p, 1])
            if corrector:
                fs = f0[i] + a0 * (out[i, O_F] - f0[i])
                fe = f0[i] + a1 * (out[i, O_F] - f0[i])
            else:
                fs = f0[i]
                fe = f0[i]
            if level == LEVEL_VALVE:
                u = rk4_substep(P, i, y, h, ps, pr, 0.0, 0.0, r0, 0.0, 0.0, r1, fs, fe, live,
                                level, dump, k1)
            else:
                u = rk4_substep(P, i, y, h, ps, pr, r0, rd0, 0.0, r1, rd1, 0.0, fs, fe, live,
                                level, dump, k1)
            out[i, O_U] = u
            check_interlocks(P, i, y, st, r1, ts)
        st[ST_PS] = ps + (target - ps) * decay
        check_supply(sp, st, ts)
        st[ST_SUBSTEPS] += 1.0
    # step-end outputs and motion rows
    for i in range(nh):
        p = hpr[i]
        mode = st[ST_MODE]
        live = mode == STARTING or mode == RUNNING or mode == STOPPING
        r = drive[k + 1, p, 0]
        rd = drive[k + 1, p, 1]
        uin = r if level == LEVEL_VALVE else 0.0
        d = derivatives(P, i, y[i, Y_S], y[i, Y_V], y[i, Y_PA], y[i, Y_PB], y[i, Y_XV],
                        y[i, Y_XVD], y[i, Y_I], y[i, Y_Z], y[i, Y_L], st[ST_PS], pr, r, rd, uin,
                        out[i, O_F], live, level, dump_opening(sp, st[ST_PS]))
        out[i, O_A] = d[1]
        out[i, O_U] = d[9]
        if level == LEVEL_VALVE:
            out[i, O_R] = y[i, Y_S]
            out[i, O_RD] = 0.0
        else:
            out[i, O_R] = r
            out[i, O_RD] = rd
        out[i, O_E] = out[i, O_R] - y[i, Y_S]
        mot[1, p, 0] = y[i, Y_S]
        mot[1, p, 1] = y[i, Y_V]
        mot[1, p, 2] = d[1]
