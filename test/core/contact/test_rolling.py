"""A wheel rolled along a flat pan at constant speed: its forces and moment must not depend on
its rotation phase (the rolling detent of plain points, docs/contact.md).

The wheel (data-sheet tread, 144 x 4, k_p etc. from wheel_pan_parameters) is driven
kinematically: centre at the static sink delta, speed V, spin V / (R - delta / 3) (near free
rolling), contact_pass committing every step; the patch is renewed (rolled > 2.5 patch
half-lengths) before the last 3 point spacings are scored.

Bounds (docs/contact.md, "Tread strips"), without friction (the strips change the normal
force only; their friction is the points' brush, whose fore-aft ripple, 9-100 N depending on
the sink, is the same for both and is not bounded here): a strip's force is exact for a depth
linear along the tread; the tread's curvature 1/R over a strip of half-length h changes its
depth by at most h^2 / (2 R). Only strips whose set changes with the phase make ripple: the
(up to) two partly touching strips at each patch edge (error <= A k_p h^2 / (2 R) each) and
the jump of the smooth interior error (A k_p h^2 / (6 R)) when a strip joins the interior, so

    normal force ripple   <= B_F = 2 (2 + 1/3) A k_p h^2 / (2 R)    (A: the area of one ring)
    moment about the axle <= B_F a                                   (a = sqrt(2 R delta), the lever)

(144 x 4: B_F = 116 N = 0.53 % of the wheel load, B_F a = 9.7 N m.) Plain points miss them:
their normal force ripple is 1.2 % of the load (266 N at 10 mm), their moment's 20-24 N m at
9 and 11 mm (a zero-mean detent stiffness of peak-to-peak A k_p a^2, 2.1e3 N m/rad).
"""
import numpy as np
import pytest

from conftest import DATA

from nposts_sim.core.contact import contact_pass, make_contact, plate, wheel_pan_parameters
from nposts_sim.rig.wheel_probe import wheel_master

KEYS = ("k_p", "c_p", "s_p", "mu", "k_a", "v_s", "d_max")
R0, W0, N_CIRC, N_WIDTH = DATA["radius"], DATA["width"], DATA["n_circ"], DATA["n_width"]


def roll(tread, delta, speed=0.2, dt=1e-4, mu=0.6):
    """(x, Fz, Fx, Ty) per step of a wheel rolled at `speed`; pair parameters for 10 mm."""
    par = wheel_pan_parameters(**dict(DATA, n_circ=N_CIRC, n_width=N_WIDTH), strips=tread == "strips")
    m = wheel_master(tread, R0, W0, N_CIRC, N_WIDTH)
    pr = {k: par[k] for k in KEYS}
    pr.update(master=0, slave=0, mu=mu)
    cm, cs = make_contact([m], [dict(body=-1, surface=plate(0.3, 0, 0, 2.0, 1.0))], [pr])
    a_patch = np.sqrt(2 * R0 * delta)
    om = speed / (R0 - delta / 3)
    n = int((2.5 * a_patch + 4 * 2 * np.pi * R0 / N_CIRC) / speed / dt)
    out = np.zeros((n, 4))
    for k in range(n):
        th = om * k * dt
        c, s = np.cos(th), np.sin(th)
        R = np.array([[[c, 0, s], [0, 1, 0], [-s, 0, c]]])
        x = np.array([[speed * k * dt, 0.0, R0 - delta]])
        F = np.zeros((1, 3)); T = np.zeros((1, 3))
        contact_pass(cm, cs, x, R, np.array([[speed, 0.0, 0.0]]), np.array([[0.0, om, 0.0]]), F, T,
                     dt, True)
        out[k] = (speed * k * dt, F[0, 2], F[0, 0], T[0, 1])
    return out, par


@pytest.mark.parametrize("tread", ["strips", "points"])
def test_rolling_forces_do_not_depend_on_phase(tread):
    exceeded = []
    for delta in (0.009, 0.010, 0.011):
        o, par = roll(tread, delta, mu=0.0)
        h = np.pi * R0 / N_CIRC
        ring = 2 * h * W0
        b_f = 2 * (2 + 1 / 3) * ring * par["k_p"] * h * h / (2 * R0)
        sp = 2 * np.pi * R0 / N_CIRC
        tail = o[o[:, 0] > o[-1, 0] - 3 * sp]
        assert tail[:, 1].mean() > 0.5 * par["load"]       # the wheel is loaded
        ripple = {"normal force": (np.ptp(tail[:, 1]), b_f),
                  "moment": (np.ptp(tail[:, 3]), b_f * np.sqrt(2 * R0 * delta))}
        exceeded += [(delta, k, v, b) for k, (v, b) in ripple.items() if v > b]
    if tread == "strips":
        assert not exceeded, exceeded
    else:   # the paper's plain points: the check catches their detent
        assert {dl for dl, _, _, _ in exceeded} >= {0.009, 0.010}, exceeded


def test_strip_sums_are_phase_invariant():
    """The strips' static force sum (what k_p is calibrated on) over 16 rotation phases varies
    by < 1e-4 relative (the curvature term: (h^2 / 2R) / delta ~ 1e-3, mostly smooth);
    plain points' by > 1e-3 (their detent)."""
    from nposts_sim.core.contact.normal import strip_depth
    h = np.pi * R0 / N_CIRC
    strips, points = [], []
    for ph in np.linspace(0, 1, 16, endpoint=False):
        phi = 2 * np.pi * (np.arange(N_CIRC) + ph) / N_CIRC
        d = 0.010 - R0 * (1 + np.sin(phi))
        strips.append(sum(strip_depth(di, -np.cos(p), h)[0] for di, p in zip(d, phi) if di > -h))
        points.append(d[d > 0].sum())
    assert np.ptp(strips) / np.mean(strips) < 1e-4
    assert np.ptp(points) / np.mean(points) > 1e-3
