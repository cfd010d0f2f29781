"""Linear oscillators against closed forms: spring-mass on a prismatic joint, the
predictor-corrector's stability limit, and the energy bookkeeping (damping, prescribed work).

Numbers measured when written (2-core machine) are quoted next to each tolerance.
"""
import copy
import os
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".cache/numba"))

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import yaml  # noqa: E402

from nposts_sim.core import SolverInstability  # noqa: E402
from nposts_sim.scene import load_scene  # noqa: E402
from nposts_sim.simulator import Simulator  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "config/scenes/examples"


def example(name):
    """Raw scene dict of an example (validated once through load_scene)."""
    path = EXAMPLES / f"{name}.yaml"
    load_scene(path)
    return yaml.safe_load(path.read_text())


def upward_crossings(t, x):
    """Times where x crosses 0 upwards, linearly interpolated (the curvature of a sinusoid
    vanishes at its zero, so the interpolation error is O(h^3) per crossing)."""
    i = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


def peaks(x):
    """Local maxima, refined by a parabola through the three samples around each."""
    i = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    a, b, c = x[i - 1], x[i], x[i + 1]
    return b - 0.125 * (a - c) ** 2 / (a - 2 * b + c)


def point_oscillator(k=100.0, m=1.0, c=0.0, dt=None, force=False, energy_bound=0.05, v0=1.0):
    """A point-mass node on a truss to the ground, moving along the truss line (no joint, so
    the truss is the only stiffness and omega dt is exactly what the test sets)."""
    solver = {"energy_bound": energy_bound}
    if dt is not None:
        solver.update(dt=dt, force_dt=force, output_rate=1.0 / dt)
    return {
        "name": "point_oscillator", "gravity": [0.0, 0.0, 0.0],
        "bodies": [{"name": "ground", "fixed": True},
                   {"name": "node", "kind": "point", "mass": m, "position": [1.0, 0.0, 0.0],
                    "velocity": [v0, 0.0, 0.0]}],
        "elements": [{"name": "spring", "type": "truss", "body1": "ground", "body2": "node",
                      "point1": [0.0, 0.0, 0.0], "point2": [1.0, 0.0, 0.0], "stiffness": k,
                      "damping": c}],
        "solver": solver,
    }


# --- 1. spring-mass on a prismatic joint ------------------------------------------------

def test_spring_mass_period_matches_closed_form():
    d = example("spring_mass")
    d["elements"][0]["damping"] = 0.0
    sim = Simulator(d)
    m, k = 2.0, 800.0
    # The rail's penalty pins act only across the axis (line pins), and at 1e7 N/m they are
    # ~100x stiffer in frequency than the 800 N/m spring: they bound dt (1.25e-4 s) but do not
    # load the axial motion at all; any pin gap would show as cross-axis motion.
    assert "rail" in sim.built.dt_element
    res = sim.run(3.0, output_rate=20000.0)
    x = res.body("slider")[:, 0] - 0.2
    period = np.diff(upward_crossings(res.t, x)).mean()
    exact = 2 * np.pi * np.sqrt(m / k)
    # trapezoid phase error (omega dt)^2 / 12 = 5.2e-7 at omega dt = 2.5e-3 (measured 5.2e-7);
    # crossing interpolation at 20 kHz adds < 1e-9. 2e-6 leaves room, 10x below any O(dt) bug.
    assert abs(period / exact - 1) < 2e-6
    # prismatic: no motion off the axis beyond round-off
    assert np.max(np.abs(res.body("slider")[:, 1:])) < 1e-9


def test_spring_mass_logarithmic_decrement_matches_closed_form():
    d = example("spring_mass")                          # c = 4 N s/m: zeta = 0.05
    m, k, c = 2.0, 800.0, 4.0
    zeta = c / (2 * np.sqrt(k * m))
    res = Simulator(d).run(3.0, output_rate=20000.0)
    x = res.body("slider")[:, 0] - 0.2
    p = peaks(x)
    delta = np.mean(np.log(p[:-1] / p[1:]))
    exact = 2 * np.pi * zeta / np.sqrt(1 - zeta ** 2)
    # measured relative error 5e-7 (phase + amplitude error of the trapezoid rule ~ (w dt)^2);
    # parabolic peak refinement at 20 kHz is good to ~1e-8 in amplitude.
    assert abs(delta / exact - 1) < 1e-5
    damped_period = np.diff(upward_crossings(res.t, x)).mean()
    assert abs(damped_period / (2 * np.pi / np.sqrt(k / m) / np.sqrt(1 - zeta ** 2)) - 1) < 2e-6


# --- 7. stability limit of the predictor-corrector ---------------------------------------

def _amplification_matrix(wh):
    """One step of the scheme for x'' = -x (numpy transcription of integrate.py)."""
    M = np.empty((2, 2))
    for j, (x0, v0) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        vp = v0 - wh * x0
        xp = x0 + 0.5 * wh * (vp + v0)
        v1 = v0 + 0.5 * wh * (-x0 - xp)
        M[:, j] = (x0 + 0.5 * wh * (v1 + v0), v1)
    return M


def test_predictor_corrector_is_stable_just_below_omega_dt_2():
    wh = 1.95
    k, m = 100.0, 1.0
    omega = np.sqrt(k / m)
    sim = Simulator(point_oscillator(k, m, dt=wh / omega, force=True, energy_bound=0.0))
    assert abs(sim.dt * omega - wh) < 1e-12
    res = sim.run(2000 * sim.dt)                          # 2000 steps = 620 periods
    # energy of the recorded state itself (the core's E_SPRING is evaluated at the predicted
    # state of the corrector pass, see test_recorded_spring_energy_is_that_of_the_recorded_state)
    x = res.body("node")[:, 0] - 1.0
    e = (k * x ** 2 + m * res.v[:, 1, 0] ** 2) / (m * 1.0 ** 2)
    # spectral radius 0.90 < 1 (numerical damping); E_n <= cond(V)^2 rho^2n E_0 with V the
    # eigenvectors of the step matrix (cond 1.11; measured max E/E0 0.81 after step 1).
    lam, V = np.linalg.eig(_amplification_matrix(wh))
    assert np.max(np.abs(lam)) < 1.0
    assert e.max() <= np.linalg.cond(V) ** 2 * (1 + 1e-9)
    assert e[-1] < 1e-12                                  # 0.9^2000: decayed to nothing


def test_predictor_corrector_above_omega_dt_2_raises_solver_instability():
    wh = 2.05
    k, m = 100.0, 1.0
    omega = np.sqrt(k / m)
    sim = Simulator(point_oscillator(k, m, dt=wh / omega, force=True, energy_bound=0.0))
    assert np.max(np.abs(np.linalg.eigvals(_amplification_matrix(wh)))) > 1.0  # 1.10
    with pytest.raises(SolverInstability) as err:
        sim.run(2000 * sim.dt)
    # growth 1.10 per step: speed passes the 100 m/s bound after ~50-80 steps (measured 73)
    assert sim.steps < 200
    assert "spring" in str(err.value) and err.value.element == "truss 'spring'"


# --- 9. energy bookkeeping ------------------------------------------------------------

def _damped_balance_error(wh):
    k, m, zeta = 100.0, 1.0, 0.1
    c = 2 * zeta * np.sqrt(k * m)
    sim = Simulator(point_oscillator(k, m, c, dt=wh / 10.0, force=True, energy_bound=0.0))
    res = sim.run(3.0, output_rate=1.0 / sim.dt)          # 4.8 periods: 95 % dissipated
    e = res.energy
    assert e["dissipated"][-1] > 0.9 * 0.5               # most of the energy went to damping
    return np.max(np.abs(res.energy_ratio - 1.0))


def test_damped_spring_mass_energy_balance_converges_at_second_order():
    errs = [_damped_balance_error(wh) for wh in (0.1, 0.05, 0.025)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # measured: errors 4.4e-3, 1.2e-3, 3.0e-4 at omega dt 0.1, 0.05, 0.025 (orders 1.90, 1.97;
    # at omega dt = 0.2 the order is still 1.78: the O(dt^3) predicted-state potential lag).
    # The balance integrates the dissipated power with the trapezoid rule: 2nd order.
    assert np.all(orders >= 1.8), (errs, orders)
    # tolerance from the order: |ratio - 1| < C (omega dt)^2, C = 0.6 (measured 0.44)
    assert errs[0] < 0.6 * 0.1 ** 2


def test_damped_spring_mass_example_energy_ratio_stays_at_one():
    res = Simulator(example("spring_mass")).run(3.0)
    e = res.energy
    assert e["dissipated"][-1] > 0.8 * 0.5 * 2.0 * 0.5 ** 2   # zeta 0.05 over 9.5 periods
    # omega dt = 2.5e-3: C (omega dt)^2 = 3e-7 from the truss; the stiff pin modes are not
    # excited (prismatic motion is along their free direction). Measured 3.1e-6.
    assert np.max(np.abs(res.energy_ratio - 1.0)) < 2e-5


def _driven_scene(dt, phase):
    """A driven base (harmonic, 2 Hz, 10 mm, along z) under a 1 kg point mass on a truss:
    the base does work on the mass, which the spring-damper stores and dissipates."""
    return {
        "name": "driven", "gravity": [0.0, 0.0, -9.81],
        "bodies": [{"name": "base", "mass": 5.0, "inertia": [1, 1, 1]},
                   {"name": "node", "kind": "point", "mass": 1.0, "position": [0, 0, 0.5]}],
        "elements": [{"name": "spring", "type": "truss", "body1": "base", "body2": "node",
                      "point1": [0, 0, 0], "point2": [0, 0, 0.5], "stiffness": 2000.0,
                      "damping": 5.0, "length": 0.5 + 9.81 / 2000.0}],
        "prescribed": [{"body": "base", "axis": [0, 0, 1],
                        "motion": {"type": "harmonic", "amplitude": 0.01, "frequency": 2.0,
                                   "phase": phase}}],
        "solver": {"energy_bound": 0.0, "output_rate": 1000.0, "dt": dt, "force_dt": True},
    }


def _work_balance_error(dt, phase):
    res = Simulator(_driven_scene(dt, phase)).run(2.0)
    e = res.energy
    change = e["kinetic"] + e["gravity"] + e["spring"] + e["dissipated"] - e["balance0"]
    work = e["external_work"]
    assert np.max(np.abs(work)) > 0.3                      # the base does real work (0.6-1.2 J)
    return np.max(np.abs(change - work)) / np.max(np.abs(work))


def test_prescribed_motion_work_equals_energy_change():
    # phase pi/2: the base starts at rest (s' = 0) with s'' = -a w^2.
    errs = [_work_balance_error(dt, np.pi / 2) for dt in (1e-3, 5e-4)]
    # omega dt = 0.045 .. 0.022 for the 44.7 rad/s mode; the power is evaluated at the pass
    # times and integrated by the trapezoid rule: 2nd order. Measured max over the run
    # 1.34e-5 and 3.35e-6 of max|W| (order 2.00; 8.4e-7 at dt = 2.5e-4).
    assert errs[0] < 3e-5
    assert np.log2(errs[0] / errs[1]) >= 1.8


def test_prescribed_motion_starting_in_motion_work_equals_energy_change():
    # phase 0: the base starts at s = 0 moving at a w = 0.126 m/s
    assert _work_balance_error(1e-3, 0.0) < 3e-5


def test_effects_absent_from_the_list_are_not_computed():
    # the chain example names its effects; dropping gravity leaves it at rest
    d = example("chain")
    d["effects"] = ["joints"]
    res = Simulator(load_scene(d)).run(0.2)
    assert np.max(np.abs(res.v)) == 0.0
    d["effects"] = ["gravity", "joints"]
    res = Simulator(load_scene(d)).run(0.2)
    assert np.max(np.abs(res.v)) > 0.5


def test_simulator_validates_a_raw_dict_that_names_its_effects():
    d = example("chain")
    assert "effects" in d
    sim = Simulator(d)                 # a raw scene dict with an effects list
    assert sim.built.effects == ["gravity", "joints"]


def test_recorded_spring_energy_is_that_of_the_state_one_step_earlier():
    # every energy term is evaluated at the state the predictor pass sees (the step-start
    # state), so the energies recorded at t describe the state at t - dt, all of them alike
    k, m = 100.0, 1.0
    sim = Simulator(point_oscillator(k, m, dt=0.05, force=True, energy_bound=0.0))  # w dt 0.5
    res = sim.run(100 * sim.dt, output_rate=1.0 / sim.dt)
    x = res.body("node")[:, 0] - 1.0
    v = res.v[:, res.body_names.index("node"), 0]
    # exact to round-off: the potential and kinetic energy of the previous record's state
    np.testing.assert_allclose(res.energy["spring"][1:], 0.5 * k * x[:-1] ** 2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.energy["kinetic"][1:], 0.5 * m * v[:-1] ** 2, rtol=0, atol=1e-9)
