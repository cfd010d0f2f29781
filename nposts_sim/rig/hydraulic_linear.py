"""Linearisation of one servo-hydraulic actuator (the core's own equations, numerically).

The equilibrium under a constant axis load is solved from the kernel's `derivatives`
(core.hydraulics), the Jacobian is taken by central differences, and the closed-loop
frequency response setpoint -> displacement follows as C (j w I - A)^-1 (B_r + j w B_rd)
(the velocity feed-forward sees the setpoint rate j w r). Used by the docs' figures and the
tests that compare the simulated post against it.
"""
import numpy as np

from nposts_sim.core import hydraulics as H


def _f(row, y, ps, pr, r, rd, uin, fl, live=True, level=H.LEVEL_DISPLACEMENT):
    P = row.reshape(1, H.NHP)
    dump = 0.0        # linearised at the nominal supply: the pilot-operated dump is shut
    d = H.derivatives(P, 0, *[float(v) for v in y], float(ps), float(pr), float(r), float(rd),
                      float(uin), float(fl), live, level, dump)
    return np.array(d[:H.NY])


def equilibrium(row, ps, pr, fl, s0=0.0):
    """Static state at displacement s0 = setpoint under the axis load fl (N, incl. the post
    body's gravity). Force balance gives dp = pa - pb; the valve's two lands pass the same
    leakage flow, so ps - pa = pb - pr (xv > 0; mirrored for xv < 0); the spool opening
    carries the cross-port leakage; the integrator holds that opening."""
    A = row[H.HP_A]
    dp = -(fl + row[H.HP_MPIST] * row[H.HP_GAX] + cushion_free(row, s0)) / A
    pa, pb = 0.5 * (ps + pr + dp), 0.5 * (ps + pr - dp)
    if min(pa, pb) < 0 or max(pa, pb) > ps:
        raise ValueError(f"load {fl:g} N cannot be held: delta-P {dp:g} Pa exceeds the supply")
    drop = pa - pr if dp < 0 else ps - pa
    xv = row[H.HP_CL] * dp / (row[H.HP_KV] * np.sqrt(drop))
    y = np.zeros(H.NY)
    y[H.Y_S], y[H.Y_PA], y[H.Y_PB], y[H.Y_XV] = s0, pa, pb, xv
    y[H.Y_L] = dp
    hp = 0.0 if row[H.HP_TDP] > 0 else dp
    if row[H.HP_KI] > 0:
        y[H.Y_I] = (xv + row[H.HP_KDP] * hp) / row[H.HP_KI]
    return y


def cushion_free(row, s0):
    if abs(s0) >= row[H.HP_SCUSH]:
        raise ValueError("linearise inside the free stroke (off the cushions)")
    return 0.0


def linearise(row, ps, pr, fl, s0=0.0):
    """(A (NY,NY), B_r (NY,), B_rd (NY,), y_eq) of the closed loop at its equilibrium."""
    y0 = equilibrium(row, ps, pr, fl, s0)
    scale = np.array([1e-6, 1e-6, 1e2, 1e2, 1e-6, 1e-3, 1e-8, 1e-6, 1e2])
    A = np.zeros((H.NY, H.NY))
    for j in range(H.NY):
        e = np.zeros(H.NY)
        e[j] = scale[j]
        A[:, j] = (_f(row, y0 + e, ps, pr, s0, 0.0, 0.0, fl)
                   - _f(row, y0 - e, ps, pr, s0, 0.0, 0.0, fl)) / (2 * scale[j])
    dr = 1e-7
    Br = (_f(row, y0, ps, pr, s0 + dr, 0.0, 0.0, fl) - _f(row, y0, ps, pr, s0 - dr, 0.0, 0.0, fl)) / (2 * dr)
    Bd = (_f(row, y0, ps, pr, s0, dr, 0.0, fl) - _f(row, y0, ps, pr, s0, -dr, 0.0, fl)) / (2 * dr)
    return A, Br, Bd, y0


def frequency_response(row, ps, pr, fl, freqs_hz, s0=0.0):
    """Complex setpoint -> displacement response at freqs_hz (the linearised closed loop)."""
    A, Br, Bd, _ = linearise(row, ps, pr, fl, s0)
    out = []
    for f in np.atleast_1d(freqs_hz):
        jw = 2j * np.pi * f
        x = np.linalg.solve(jw * np.eye(H.NY) - A, Br + jw * Bd)
        out.append(x[H.Y_S])
    return np.array(out)


def bandwidth_hz(row, ps, pr, fl, s0=0.0, fmax=500.0):
    """-3 dB frequency of the setpoint -> displacement response (first crossing)."""
    f = np.geomspace(0.1, fmax, 4000)
    g = np.abs(frequency_response(row, ps, pr, fl, f, s0))
    i = np.nonzero(g < 10 ** (-3 / 20))[0]
    return float(f[i[0]]) if len(i) else np.inf


def poles(row, ps, pr, fl, s0=0.0):
    return np.linalg.eigvals(linearise(row, ps, pr, fl, s0)[0])
