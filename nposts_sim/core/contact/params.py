"""Wheel-pan contact parameters from the reference-rig data sheet's rules (build time, numpy).

The values themselves (load, masses, wheel size, deflection, ...) come from config/vehicle.yaml
through the scene (scene.contact.data_sheet_contact); nothing here repeats them.
"""
import numpy as np

from .normal import strip_depth


def patch_sums(radius, n_circ, n_width, width, deflection, n_phase=64, spatial=False, strips=False):
    """Phase-averaged discrete sums of a wheel pressed `deflection` (m) into a flat plane:
    S1 = <sum A_i d_i> (m^3), S0 = <sum_{d_i>0} A_i> (m^2), n0 = <number of points in contact>.
    Averaged over n_phase rotations of the point ring within one angular spacing (material
    points turn with the wheel); spatial=True: the one phase of spatial points (they stay put,
    wheel_points' phi_i, the one at the bottom when n_circ is a multiple of 4).
    strips=True: tread strips (kernel "Tread strips"): d_i -> the strip's mean depth d_eff,
    contact -> its contact fraction chi (normal.strip_depth), n0 counts the touching strips;
    their sums do not depend on the phase (up to the depth's curvature over a strip)."""
    A = 2 * np.pi * radius / n_circ * width / n_width
    h = np.pi * radius / n_circ
    s1 = s0 = n0 = 0.0
    phases = np.zeros(1) if spatial else (np.arange(n_phase) + 0.5) / n_phase
    n_phase = len(phases)
    for ph in phases:
        phi = 2 * np.pi * (np.arange(n_circ) + ph) / n_circ
        d = deflection - radius * (1.0 + np.sin(phi))   # plane at z = -radius + deflection
        if strips:
            g = -np.cos(phi)                          # -n . t, t = (-sin phi, 0, cos phi)
            for di, gi in zip(d[d > -h], g[d > -h]):
                deff, chi, _, _ = strip_depth(di, gi, h)
                s1 += A * n_width * deff; s0 += A * n_width * chi; n0 += n_width * (chi > 0)
            continue
        c = d > 0
        s1 += A * n_width * d[c].sum(); s0 += A * n_width * c.sum(); n0 += n_width * c.sum()
    return s1 / n_phase, s0 / n_phase, n0 / n_phase


def wheel_pan_parameters(*, n_circ, n_width, radius, width, load, deflection, zeta, mass, s_p, mu,
                         stick, d_max=0.05, spatial=False, strips=False):
    """Per-unit-area penalty/friction parameters for the wheel points of `wheel_points(radius,
    width, n_circ, n_width)` on a pan.

    Derivation (W = load, delta = deflection, S1, S0 from patch_sums, i.e. the discrete contact
    patch at static deflection, phase-averaged):
      k_p = W / S1                      static balance sum A k_p d_i = W           (N/m^3)
      k_eff = k_p S0                    tangent normal stiffness dF/d(delta)        (N/m)
                                        (continuum: 1.5 W / delta)
      c_p = 2 zeta sqrt(k_eff m) / S0   zeta of critical on m = wheel + arm mass    (N s/m^3)
      k_a = mu W / (stick S0)           total asperity stiffness k_a S0 reaches mu W at `stick` (N/m^3)
      v_s = stick sqrt(k_a S0 / m) / 2  Coulomb-element slope mu W / v_s = critical damping of
                                        the stick mode (k_a S0, m)                   (m/s)
    At the data sheet's values (n_circ=144, n_width=4, W = 21.86 kN): k_p ~ 9.1e7 N/m^3,
    c_p ~ 1.2e5 N s/m^3, k_a ~ 3.6e8 N/m^3,
    v_s ~ 0.15 m/s, s_p 0.2, mu 0.6, d_max 0.05 m. Returns a dict usable as a pair description
    (k_p c_p s_p mu k_a v_s d_max) plus the derived k_eff, c_eff, S0, S1, n_contact.
    spatial: the points are spatial (kernel module docstring): the sums at their fixed phase.
    strips: tread strips (geometry.wheel_tread, kernel "Tread strips"): the strips' sums.
    """
    s1, s0, n0 = patch_sums(radius, n_circ, n_width, width, deflection, spatial=spatial, strips=strips)
    return _rule(s1, s0, n0, load=load, zeta=zeta, mass=mass, s_p=s_p, mu=mu, stick=stick, d_max=d_max)


def _rule(s1, s0, n0, *, load, zeta, mass, s_p, mu, stick, d_max):
    """The pair parameters from the patch sums S1, S0 (wheel_pan_parameters' derivation)."""
    k_p = load / s1
    k_eff = k_p * s0
    c_eff = 2.0 * zeta * np.sqrt(k_eff * mass)
    k_a = mu * load / (stick * s0)
    v_s = 0.5 * stick * np.sqrt(k_a * s0 / mass)
    return dict(k_p=k_p, c_p=c_eff / s0, s_p=s_p, mu=mu, k_a=k_a, v_s=v_s, d_max=d_max,
                k_eff=k_eff, c_eff=c_eff, S0=s0, S1=s1, n_contact=n0, load=load)


def patch_parameters(*, area, load, deflection, zeta, mass, s_p, mu, stick, d_max=0.05):
    """Per-unit-area parameters for a flat patch of points (geometry.patch_points) of total
    area `area` on a flat surface, by wheel_pan_parameters' rule with every point in contact
    at the same depth: S0 = area, S1 = area deflection, so k_p = W / (area deflection) (the
    patch carries W = load at depth `deflection`), k_eff = W / deflection; c_p, k_a, v_s as
    for the wheel. Returns the same keys as wheel_pan_parameters (n_contact None)."""
    return _rule(float(area) * deflection, float(area), None, load=load, zeta=zeta, mass=mass,
                 s_p=s_p, mu=mu, stick=stick, d_max=d_max)
