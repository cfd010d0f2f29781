"""Compound pendulum on a penalty revolute joint: small- and large-amplitude periods against
closed forms, and the penalty joint's drift against its stiffness."""
import os
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".cache/numba"))

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import yaml  # noqa: E402
from scipy.special import ellipk  # noqa: E402

from nposts_sim.core import SolverInstability  # noqa: E402
from nposts_sim.scene import load_scene  # noqa: E402
from nposts_sim.simulator import Simulator  # noqa: E402

PENDULUM = Path(__file__).resolve().parents[2] / "config/scenes/examples/pendulum.yaml"
M, L, I_CG, G = 1.0, 0.5, 0.02, 9.81          # the example's bob
J = M * L ** 2 + I_CG                         # inertia about the pivot


def pendulum(theta0_deg, stiffness=None):
    """The example scene released from rest at theta0 from the downward vertical.
    energy_bound 0: see test_pendulum_released_from_rest_passes_the_energy_health_check."""
    load_scene(PENDULUM)
    d = yaml.safe_load(PENDULUM.read_text())
    th = np.radians(theta0_deg)
    bob = d["bodies"][1]
    bob["position"] = [L * np.sin(th), 0.0, -L * np.cos(th)]
    # the body turns with its arm (irrelevant for this isotropic inertia, kept consistent)
    bob["rotation"] = {"axis": [0.0, 1.0, 0.0], "angle": float(th)}
    if stiffness is not None:
        d["joints"][0]["stiffness"] = float(stiffness)
    d.setdefault("solver", {})["energy_bound"] = 0.0
    return d


def swing_angle(res):
    p = res.body("bob")
    return np.arctan2(p[:, 0], -p[:, 2])


def measured_period(res):
    th = swing_angle(res)
    i = np.nonzero((th[:-1] < 0) & (th[1:] >= 0))[0]
    tc = res.t[i] - th[i] * (res.t[i + 1] - res.t[i]) / (th[i + 1] - th[i])
    return np.diff(tc).mean()


def test_pendulum_small_angle_period_matches_closed_form():
    th0 = np.radians(1.0)
    res = Simulator(pendulum(1.0)).run(3.2, output_rate=10000.0)   # 2 crossings + margin
    T0 = 2 * np.pi * np.sqrt(J / (M * G * L))                        # 1.4739 s
    rel = measured_period(res) / T0 - 1
    # the amplitude correction theta0^2 / 16 = 1.9e-5 is the expected difference; numerics
    # (trapezoid (w dt)^2/12 ~ 1e-9, pivot compliance load/k/L ~ 3e-7, crossing interpolation
    # at 10 kHz) stay below 1e-6. Measured rel = 1.9082e-5, rel - th0^2/16 = 4.3e-8.
    assert abs(rel - th0 ** 2 / 16) < 1e-6, rel


def test_pendulum_90_degree_period_matches_elliptic_integral():
    th0 = np.radians(90.0)
    res = Simulator(pendulum(90.0)).run(3.6, output_rate=10000.0)
    T = 4 * np.sqrt(J / (M * G * L)) * ellipk(np.sin(th0 / 2) ** 2)  # 1.7398 s
    rel = measured_period(res) / T - 1
    # same numerical budget as the small-angle case plus the energy the penalty pins'
    # damping (zeta 0.2 of the ~2e4 rad/s pin modes) takes: it is < 1e-7 of m g L here.
    # Measured rel = 1.5e-7.
    assert abs(rel) < 2e-6, rel


def test_pendulum_amplitude_is_kept_over_a_swing():
    res = Simulator(pendulum(90.0)).run(1.8, output_rate=2000.0)
    # the far turning point at -90 deg: energy conservation; numerical damping of the
    # trapezoid scheme at w dt ~ 5e-5 is ~(w dt)^4: nothing; pin damping < 1e-7.
    # measured -89.99999996 deg
    assert abs(np.degrees(swing_angle(res).min()) + 90.0) < 1e-4
    # energy ratio after the start-up transient (1.2e-4 at 0.5 ms, see the xfail below)
    assert np.max(np.abs(res.energy_ratio[100:] - 1)) < 1e-5


def test_pendulum_released_from_rest_passes_the_energy_health_check():
    Simulator(PENDULUM).run(0.01)             # the unmodified example, default energy_bound


def test_pendulum_released_from_rest_energy_ratio_settles():
    # what the health check sees when it is off: a start-up transient, then (from 50 ms on)
    # measured max |ratio - 1| = 1.5e-6
    res = Simulator(pendulum(90.0)).run(1.0, output_rate=1000.0)
    assert np.max(np.abs(res.energy_ratio[50:] - 1)) < 1e-5


STIFFNESSES = (1e5, 1e6, 1e7, 1e8)


def max_gap(k):
    res = Simulator(pendulum(90.0, k)).run(0.6, output_rate=2000.0)   # past the bottom (0.43 s)
    return res.max_joint_gap.max()


def test_penalty_joint_drift_is_load_over_stiffness():
    # largest pivot load at the bottom of a 90 deg release: m g + m L w^2 with
    # w^2 = 2 m g L / J; shared by the revolute's two pins (CG midway between them)
    load = M * G * (1 + 2 * M * L ** 2 / J)        # 27.98 N
    gaps = np.array([max_gap(k) for k in STIFFNESSES])
    ratio = gaps * np.array(STIFFNESSES) / (load / 2)
    # the pin modes (sqrt(k / m_eff) = 450 .. 14000 rad/s, zeta 0.2) are 100x .. 5000x faster
    # than the swing (3.6 rad/s), so the gap follows the load quasi-statically: measured
    # gap k / (load / 2) = 0.99994, 0.999994, 0.9999994, 0.99999994 for k = 1e5 .. 1e8
    # (gap 1.40e-4 .. 1.40e-7 m). 1e-3 leaves room for the (w_swing / w_pin)^2 dynamic share.
    assert np.all(np.abs(ratio - 1) < 1e-3), ratio
    slope = np.polyfit(np.log(STIFFNESSES), np.log(gaps), 1)[0]
    assert abs(slope + 1) < 1e-3, slope              # gap ~ 1/k
    assert np.all(np.diff(gaps) < 0)
