"""Stable explicit step bound of the contact elements (build time, numpy).

For each pair a contact patch is estimated: master points within `depth` (m) of the master
surface's lowest point along its body -z axis are in contact with a flat slave (for a wheel,
any radial direction is equivalent). With S0 = sum A over those points and N = k_p sum A (depth - h):
  normal:   k = k_p S0, c = c_p S0, mass m_n (reduced mass of both bodies along body z)
  friction: k = k_a S0 (asperity spring), c = mu N / v_s (Coulomb-element slope), mass m_t
            (reduced tangential mass at the lowest point, incl. the rotation r^2 / I of the
            master body about its softest axis; the slave side is taken as translation only)
  dt <= (2 / omega) (sqrt(1 + zeta^2) - zeta), omega = sqrt(k / m), zeta = c / (2 sqrt(k m)),
  i.e. omega dt = 2 undamped and 2 m / c for a pure damper (the predictor-corrector limit).
Pass np.inf as the mass of a prescribed/fixed body.
"""
import numpy as np


def _spring_damper_dt(k, c, m):
    if not np.isfinite(m):
        return np.inf
    if k <= 0:
        return 2.0 * m / c if c > 0 else np.inf
    om = np.sqrt(k / m)
    z = c / (2.0 * np.sqrt(k * m))
    return 2.0 / om * (np.sqrt(1.0 + z * z) - z)


def contact_dt_limit(cm, masses, inertias, depth=0.02):
    """Returns (dt_min s, text naming the limiting pair and element, per-pair list of dicts).

    masses (nb,) kg, inertias (nb,3) principal body-frame moments (or (nb,3,3)) kg m^2; body -1
    (world) counts as infinite mass. depth (m): estimated worst penetration (default 2x the 10 mm
    static deflection).
    """
    masses = np.asarray(masses, float)
    inertias = np.asarray(inertias, float)
    if inertias.ndim == 3:
        inertias = np.einsum("bii->bi", inertias)

    def inv_m(b):
        return 0.0 if b < 0 else 1.0 / masses[b]

    rows = []
    for p in range(len(cm.pr_master)):
        ms, ss = cm.pr_master[p], cm.pr_slave[p]
        mb, sb = cm.m_body[ms], cm.s_body[ss]
        P = cm.pts[cm.m_pt0[ms]:cm.m_pt0[ms + 1]]
        A = cm.pt_area[cm.m_pt0[ms]:cm.m_pt0[ms + 1]]
        h = P[:, 2] - P[:, 2].min()
        c = h < depth
        S0 = A[c].sum()
        N = cm.k_p[p] * (A[c] * (depth - h[c])).sum()
        r = P[np.argmin(P[:, 2])]
        im_n = inv_m(mb) + inv_m(sb)
        im_t = inv_m(sb)
        if mb >= 0:
            rot = 0.0
            for t in (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])):
                rot = max(rot, (np.cross(r, t) ** 2 / inertias[mb]).sum())
            im_t += 1.0 / masses[mb] + rot
        m_n = 1.0 / im_n if im_n > 0 else np.inf
        m_t = 1.0 / im_t if im_t > 0 else np.inf
        dt_n = _spring_damper_dt(cm.k_p[p] * S0, cm.c_p[p] * S0, m_n)
        dt_f = _spring_damper_dt(cm.k_a[p] * S0, cm.mu[p] * N / cm.v_s[p], m_t)
        rows.append(dict(pair=p, master_body=int(mb), slave_body=int(sb), S0=S0, N=N, m_n=m_n, m_t=m_t,
                         k_n=cm.k_p[p] * S0, c_n=cm.c_p[p] * S0, k_t=cm.k_a[p] * S0,
                         c_t=cm.mu[p] * N / cm.v_s[p], dt_normal=dt_n, dt_friction=dt_f))
    if not rows:
        return np.inf, "no contact pairs", rows
    best = min(rows, key=lambda r: min(r["dt_normal"], r["dt_friction"]))
    el = "normal penalty" if best["dt_normal"] <= best["dt_friction"] else "friction (asperity + Coulomb slope)"
    dt = min(best["dt_normal"], best["dt_friction"])
    text = (f"contact pair {best['pair']} (master body {best['master_body']} / slave body {best['slave_body']}): "
            f"{el} dt <= {dt:.3e} s (normal k={best['k_n']:.3e} N/m c={best['c_n']:.3e} N s/m m={best['m_n']:.1f} kg; "
            f"friction k={best['k_t']:.3e} N/m c={best['c_t']:.3e} N s/m m={best['m_t']:.1f} kg; depth estimate)")
    return dt, text, rows
