"""Grouped (coloured) finite-difference Jacobians (calib/jacobian.py): exact where a wheel's
parameters act on its own arm only, the rig's hull coupling measured against the full one, and
a grouped fit that ends at the full-Jacobian fit's optimum (calib/fit.py: the full-Jacobian
fit continues from the grouped stage's end point)."""
import numpy as np

from nposts_sim.calib.fit import Evaluator, calibrate
from nposts_sim.calib.jacobian import colour, coupling, grouped
from nposts_sim.calib.params import ParamSet, parse_names
from nposts_sim.engine import Engine

BASE = {"name": "rig_bolted", "rig": {"variant": "bolted"}}


def test_colouring_puts_one_parameter_of_every_wheel_in_a_group():
    arm = np.array([0, 1, 2, 0, 1, 2, -1, 2])      # 2 kinds x 3 wheels, a global, one more
    assert colour(arm) == [[0, 1, 2], [3, 4, 5], [6], [7]]
    assert colour(np.array([0, 1, 2, 3])) == [[0, 1, 2, 3]]


def test_grouped_equals_full_without_coupling():
    """Arm a's residuals depend on wheel a's parameters only (nonlinearly, and across kinds),
    a global parameter acts on every arm: the grouped Jacobian is the full forward-difference
    one to the last bit (both compute the same floating-point differences)."""
    n_arm, n_t = 5, 40
    t = np.linspace(0.0, 3.0, n_t)
    param_arm = np.array(list(range(n_arm)) * 3 + [-1])       # 3 kinds x 5 wheels + global
    row_arm = np.tile(np.arange(n_arm), n_t)
    rng = np.random.default_rng(3)
    x0 = 1.0 + 0.1 * rng.standard_normal(param_arm.size)

    def r_one(x):
        k, c, f, g = x[:5], x[5:10], x[10:15], x[15]
        th = np.sin(np.outer(t, k) * g) * np.exp(-np.outer(t, c)) + f ** 2 * np.cos(t)[:, None]
        return th.ravel()                     # (n_t, n_arm) row-major, as the Evaluator's

    residuals = lambda X: [r_one(x) for x in X]      # noqa: E731
    h = 0.01 * (1.0 + np.arange(param_arm.size) % 4)
    Jg = grouped(residuals, x0, h, param_arm, row_arm)
    r0 = r_one(x0)
    Jf = np.column_stack([(r_one(x0 + np.eye(x0.size)[j] * h[j]) - r0) / h[j]
                          for j in range(x0.size)])
    assert np.array_equal(Jg, Jf)
    off, own, tot = coupling(Jf, Jg, param_arm, row_arm)
    assert np.all(off == 0) and np.all(own == 0) and np.all(tot == 0)


def test_coupling_reports_what_the_grouped_jacobian_misses():
    """Two arms, two wheels, one kind: arm 0 feels wheel 1 by a quarter of its own. The
    grouped column of wheel 0 reads arm 0 under both perturbations (1 + 0.25) and zero on arm 1
    (where the full column has 0.1)."""
    Jf = np.array([[1.0, 0.25], [0.1, 1.0]])
    lin = lambda X: [Jf @ x for x in X]     # noqa: E731
    Jg = grouped(lin, np.zeros(2), np.ones(2), np.array([0, 1]), np.array([0, 1]))
    np.testing.assert_allclose(Jg, [[1.25, 0.0], [0.0, 1.1]], rtol=1e-15)
    off, own, tot = coupling(Jf, Jg, np.array([0, 1]), np.array([0, 1]))
    np.testing.assert_allclose(off, [0.1 / np.hypot(1, 0.1), 0.25 / np.hypot(1, 0.25)])
    np.testing.assert_allclose(own, [0.25, 0.1])


def test_on_the_rig_the_grouped_columns_are_the_sums_of_their_groups_full_columns(bags, truth):
    """Bolted twin, stiffness of L1 and L2 (one group) at the truths. The grouped column of a
    wheel is, on its own arm, the sum of its group's full columns (both perturbations act at
    once): they differ by the cross term h_1 h_2 d2r/dx1dx2, a second-order term of the size
    of each forward difference's own truncation error, estimated here from the backward
    differences (|r(x+h) - 2 r(x) + r(x-h)| / 2h); the tolerance is twice their sum. What the
    grouped column leaves out (the other arm's rows) is not small on this rig: the wheels
    stand on the posts, so an arm's angle follows the hull's pose, which every torsion bar
    moves (docs/calibration.md)."""
    pset = ParamSet(BASE, parse_names("stiffness:L[12]"))
    x = np.array([truth["stiffness:L1"], 1.0])
    with Engine(workers=0) as eng:
        ev = Evaluator(pset, [bags["quiet"]], eng)
        Jf, Jg = ev.jac(x), ev.grouped_jac(x)
        h = ev.steps(x)
        r0 = ev.fun(x)
        back = ev.residuals([x - np.eye(2)[j] * h[j] for j in range(2)])
    assert ev.runs == 6            # base, 2 columns, 1 group, 2 backward points
    arm = ev.row_arm
    trunc = [np.abs(Jf[:, j] - (r0 - back[j]) / h[j]) / 2 for j in range(2)]
    for j in range(2):
        rows = arm == j
        defect = np.linalg.norm(Jg[rows, j] - (Jf[rows, 0] + Jf[rows, 1]))
        tol = 2.0 * (np.linalg.norm(trunc[0][rows]) + np.linalg.norm(trunc[1][rows]))
        assert defect <= tol, (j, defect, tol, np.linalg.norm(Jf[rows, j]))
    off, own, tot = coupling(Jf, Jg, pset.param_arm, arm)
    print(f"bolted twin, stiffness L1/L2: off-arm share {off}, own-arm error {own}")
    assert np.all(off > 0.1) and np.all(own > 0.1)


def test_grouped_fit_on_the_twin_ends_at_the_full_fits_optimum(bags, truth):
    """Stiffness of L1 and L2 and damping of L1 on the bolted twin (4 s bag; truths L1 1.06 /
    0.85, L2 1): the grouped fit (groups [stiffness L1, L2], [damping L1]) followed by the
    full-Jacobian fit from its end point recovers the truths within the recovery test's
    tolerance (twice the 95 % half-width) and lands within 0.3 sigma of the full-Jacobian
    fit's estimate from the start (both stop at the optimiser's xtol, 1e-3 of the scales,
    about 0.2 sigma here), with the same intervals (5 %: Jacobians at points that close)."""
    pset = ParamSet(BASE, parse_names("stiffness:L[12],damping:L1"))
    tru = np.array([truth.get(n, 1.0) for n in pset.names])
    with Engine(workers=0) as eng:
        fd = calibrate(pset, [bags["quiet"]], eng, log=lambda m: None)
        gr = calibrate(pset, [bags["quiet"]], eng, log=lambda m: None, jacobian="grouped")
    assert gr.grouped >= 1 and gr.jacobians >= 1
    assert np.all(gr.identifiable), gr.reason
    assert np.all(np.abs(gr.x - tru) <= 2.0 * gr.half95), (gr.x, gr.half95)
    assert np.all(np.abs(gr.x - fd.x) <= 0.3 * gr.sigma), (gr.x - fd.x) / gr.sigma
    np.testing.assert_allclose(gr.half95, fd.half95, rtol=0.05)
    print("fd", fd.runs, "runs,", fd.jacobians, "J; grouped", gr.runs, "runs,", gr.grouped,
          "grouped J,", gr.jacobians, "full J; grouped end point", gr.grouped_offset, "sigma off")
