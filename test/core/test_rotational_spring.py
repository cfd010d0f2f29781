"""Rotational spring element: tabulated torque, stops and asperity friction against statics.

An arm (10 kg at L = 0.5 m, CG horizontal at theta = 0) on a revolute joint about world y;
gravity gives the moment m g L cos(theta) driving theta up (theta = rotation of the arm about
+y relative to the ground = the arm dropping). The element is the only other moment.
"""
import os
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".cache/numba"))

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from nposts_sim.simulator import Simulator  # noqa: E402

M, L, G, I_CG = 10.0, 0.5, 9.81, 0.1
J = M * L ** 2 + I_CG
LOAD = M * G * L                              # 49.05 N m at theta = 0

TABLE_ANGLE = [-0.5, 0.0, 0.1, 0.2, 0.3, 0.5]   # rad
TABLE_TORQUE = [250.0, 0.0, -20.0, -60.0, -140.0, -400.0]   # N m: progressive, restoring


def arm_scene(element, theta0=0.0, stiffness=1e8):
    c, s = np.cos(theta0), np.sin(theta0)
    el = {"name": "hinge_spring", "type": "rotational_spring", "body1": "ground",
          "body2": "arm", "axis": [0.0, 1.0, 0.0], "angle": theta0}
    el.update(element)
    return {
        "name": "arm", "gravity": [0.0, 0.0, -G],
        "bodies": [{"name": "ground", "fixed": True},
                   {"name": "arm", "mass": M, "inertia": [I_CG] * 3,
                    "position": [L * c, 0.0, -L * s],
                    "rotation": {"axis": [0, 1, 0], "angle": theta0}}],
        "joints": [{"name": "hinge", "type": "revolute", "body1": "ground", "body2": "arm",
                    "point": [0.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0], "stiffness": stiffness}],
        "elements": [el],
        "solver": {"energy_bound": 0.0, "output_rate": 200.0},
    }


def table_torque(theta):
    """T(theta) with the core's end-slope extrapolation."""
    x, y = np.array(TABLE_ANGLE), np.array(TABLE_TORQUE)
    if theta < x[0]:
        return y[0] + (y[1] - y[0]) / (x[1] - x[0]) * (theta - x[0])
    if theta > x[-1]:
        return y[-1] + (y[-1] - y[-2]) / (x[-1] - x[-2]) * (theta - x[-1])
    return float(np.interp(theta, x, y))


def test_tabulated_spring_static_deflection_matches_the_table():
    el = {"torque": {"angle": TABLE_ANGLE, "torque": TABLE_TORQUE},
          "damping": 50.0, "damping_mode": "implicit"}        # zeta ~ 0.8 about the equilibrium
    res = Simulator(arm_scene(el)).run(2.5)
    theta_eq = brentq(lambda th: table_torque(th) + LOAD * np.cos(th), 0.0, 0.3)  # 0.1700 rad
    th = res.angle("hinge_spring")
    # settled: exp(-zeta w t) ~ 1e-8 at 2.5 s; pivot compliance (m g / 2 k = 5e-7 m over the
    # 0.1 m pin span) tilts nothing about y, so the residual is round-off. Measured 0.1708398656 vs 0.1708398656 (1.3e-11).
    assert abs(th[-1] - theta_eq) < 1e-5, (th[-1], theta_eq)
    assert 0.1 < theta_eq < 0.2                             # on the 400 N m/rad segment
    # the element reports the moment it applies: at rest it carries the load
    assert abs(res.rs[-1, 0, 2] + LOAD * np.cos(theta_eq)) < 1e-3
    # angle measured by the element agrees with the arm's geometry
    p = res.body("arm")[-1]
    assert abs(np.arctan2(-p[2], p[0]) - th[-1]) < 1e-5


def test_stop_engages_at_its_angle_within_load_over_stop_stiffness():
    hi, k_stop, k_lin = 0.2, 1.0e4, 50.0
    el = {"stiffness": k_lin, "stops": {"upper": hi, "stiffness": k_stop, "damping": 20.0}}
    res = Simulator(arm_scene(el, theta0=hi)).run(2.0)      # released from rest on the stop
    th = res.angle("hinge_spring")

    def residual(t):
        return -k_lin * t - k_stop * max(t - hi, 0.0) + LOAD * np.cos(t)
    theta_eq = brentq(residual, hi - 0.1, hi + 0.1)
    static = theta_eq - hi                                   # 3.8e-3 rad = net load / k_stop
    assert 0.0 < static < LOAD / k_stop
    # a step load on a damped spring overshoots by at most 2x its static deflection
    assert th.max() - hi <= 2 * static * (1 + 1e-3), (th.max() - hi, static)
    # zeta of the stop mode = 20 / (2 sqrt(k_stop J)) = 0.06: after 2 s ~ exp(-6) 0.2 %
    # residual ringing; measured overshoot 6.9e-3 rad vs static 3.78e-3, final error 3e-9.
    assert abs(th[-1] - theta_eq) < 0.01 * static
    assert th.min() > hi - 1e-3                             # never rebounds off the stop


def test_stop_is_inactive_before_its_angle():
    el = {"stiffness": 50.0, "stops": {"upper": 0.8, "stiffness": 1.0e4}}
    res = Simulator(arm_scene(el)).run(0.25)                # falls from 0 to 0.53 rad
    th = res.angle("hinge_spring")
    assert 0.3 < th.max() < 0.8
    np.testing.assert_allclose(res.rs[:, 0, 2], -50.0 * th, atol=1e-9)   # spring only


def friction_scene(moment):
    return arm_scene({"friction": {"moment": moment, "stiffness": 1.0e4, "slip_rate": 0.01}})


def test_friction_holds_a_load_below_its_moment_without_creep():
    fm, fk = 60.0, 1.0e4                                    # holds 49 N m
    res = Simulator(friction_scene(fm)).run(5.0)
    th = res.angle("hinge_spring")
    stick = LOAD / fk                                       # 4.9e-3 rad asperity deflection
    # regularised Coulomb slope fm / slip_rate = 6000 N m s/rad against fk: overdamped,
    # time constant 0.6 s, so no overshoot; settled after 5 s (exp(-8)). Measured max
    # 4.90377e-3 rad against load cos(theta) / fk = 4.90494e-3 rad.
    assert th.max() <= stick * (1 + 1e-3)
    assert abs(th[-1] - stick * np.cos(stick)) < 1e-3 * stick
    late = th[res.t > 2.0]
    assert np.all(np.diff(late) >= -1e-12)                  # creeps neither on nor back
    assert abs(res.rs[-1, 0, 3] + LOAD * np.cos(th[-1])) < 1e-2   # friction carries the load


def test_friction_slips_above_its_moment():
    fm, vs = 20.0, 0.01                                     # 49 N m load > 20 N m
    res = Simulator(friction_scene(fm)).run(0.4)
    th = res.angle("hinge_spring")
    rate = res.rs[:, 0, 1]
    assert th[-1] > 0.3
    slipping = rate > 10 * vs
    np.testing.assert_allclose(res.rs[slipping, 0, 3], -fm, rtol=1e-9)
    # reference: J theta'' = m g L cos(theta) - fm sat(theta' / vs), the asperity spring
    # saturated (it only adds the stick deflection fm / fk = 2e-3 rad at the start)
    ref = solve_ivp(lambda t, y: [y[1], (LOAD * np.cos(y[0]) - fm * min(1.0, y[1] / vs)) / J],
                    (0, 0.4), [0.0, 0.0], rtol=1e-10, atol=1e-12, dense_output=True,
                    max_step=1e-4)
    # offset by the stick deflection at the start (2e-3 of ~0.4 rad) and the pivot
    # compliance; measured 0.85654 vs 0.85646 rad (9.6e-5 relative).
    assert abs(th[-1] / ref.sol(0.4)[0] - 1) < 1e-3
