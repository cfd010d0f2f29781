"""Free rigid-body rotation (eq 2, 4, 5): Dzhanibekov flip against Euler's equations,
conservation of energy and world angular momentum and their convergence order, and the
orthonormality of the rotation matrix over a million Rodrigues updates."""
import os
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".cache/numba"))

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from nposts_sim.core.rotation import orthonormality_error  # noqa: E402
from nposts_sim.scene import load_scene  # noqa: E402
from nposts_sim.simulator import Simulator  # noqa: E402

TUMBLING = Path(__file__).resolve().parents[2] / "config/scenes/examples/tumbling_body.yaml"
I = np.diag([1.0, 2.0, 3.0])
W0 = np.array([0.001, 5.0, 0.001])


def tumbling(dt, w0=W0, output_rate=None):
    load_scene(TUMBLING)
    d = yaml.safe_load(TUMBLING.read_text())
    d["bodies"][0]["angular_velocity"] = [float(v) for v in w0]
    d["solver"]["dt"] = dt
    if output_rate:
        d["solver"]["output_rate"] = output_rate
    return d


def euler_reference(t_end, w0=W0):
    """Euler's equations I w' = -w x I w, DOP853 at rtol 1e-12: ~1e-10 accurate."""
    Iv = np.diag(I)

    def f(t, w):
        return -np.cross(w, Iv * w) / Iv

    return solve_ivp(f, (0, t_end), w0, method="DOP853", rtol=1e-12, atol=1e-14,
                     dense_output=True)


def first_flip_time(t, wy):
    i = int(np.nonzero(wy < 0)[0][0])
    return t[i - 1] - wy[i - 1] * (t[i] - t[i - 1]) / (wy[i] - wy[i - 1])


def invariants(res):
    w = res.w[:, 0]
    energy = 0.5 * np.einsum("ni,ij,nj->n", w, I, w)
    L = np.einsum("nij,jk,nk->ni", res.R[:, 0], I, w)        # world frame: R I w
    return energy, L


def test_dzhanibekov_first_flip_time_matches_euler_equations():
    sim = Simulator(tumbling(1e-3, output_rate=1000.0))
    res = sim.run(5.0)
    t_sim = first_flip_time(res.t, res.w[:, 0, 1])
    ref = euler_reference(5.0)
    tt = np.linspace(0, 5.0, 500001)
    t_ref = first_flip_time(tt, ref.sol(tt)[1])
    # flip at 3.54 s ~ ln(amplitude / perturbation) / growth rate (2.9 /s). A relative phase
    # error e of the scheme shifts it by e t_flip; e ~ (w dt)^2 / 12 = 2e-6 at w dt = 5e-3,
    # and the exponential growth amplifies the initial perturbation's error by nothing more.
    # "A few percent" would only catch gross errors; measured t_flip 3.538719 s vs 3.538716 s
    # (relative 9.8e-7); whole history within 5.1e-5 rad/s.
    assert 3.0 < t_ref < 4.0
    assert abs(t_sim / t_ref - 1) < 1e-4, (t_sim, t_ref)
    # the whole body-frame history, not just the crossing: after the flip w_y ~ -5
    np.testing.assert_allclose(res.w[:, 0], ref.sol(res.t).T, atol=2e-3)


def _errors(dt):
    res = Simulator(tumbling(dt, output_rate=1.0 / (8 * 4e-3))).run(5.0)
    e, L = invariants(res)
    e0 = 0.5 * W0 @ I @ W0
    L0 = I @ W0
    return (np.max(np.abs(e - e0)) / e0, np.max(np.linalg.norm(L - L0, axis=1)) / np.linalg.norm(L0))


def test_tumbling_body_conserves_energy_and_world_angular_momentum_at_second_order():
    dts = (4e-3, 2e-3, 1e-3)
    errs = np.array([_errors(dt) for dt in dts])               # (3, 2): energy, momentum
    orders = np.log2(errs[:-1] / errs[1:])
    # trapezoid rule on eq 2 and eq 4b: 2nd order in w dt (w dt = 0.02 .. 0.005 here).
    # Measured max relative errors over 5 s (through the flip) at dt = 4, 2, 1 ms:
    # energy 7.7e-7, 9.6e-8, 1.2e-8 (order 3.00: the trapezoid rule on Euler's equations
    # conserves the kinetic energy one order better), world angular momentum 5.0e-5,
    # 1.2e-5, 3.1e-6 (order 2.00).
    assert np.all(orders >= 1.8), (errs, orders)
    # magnitude bound C (w dt)^2 with C = 1 at dt = 1e-3 (w dt = 5e-3): 2.5e-5
    assert np.all(errs[-1] < (5.0 * 1e-3) ** 2), errs


def test_rotation_matrix_stays_orthonormal_over_a_million_steps():
    w0 = np.array([1.0, 5.0, 2.0])                         # a generic tumble
    sim = Simulator(tumbling(1e-3, w0, output_rate=1.0))
    res = sim.run(1000.0)                                   # 1e6 steps, ~1 s
    assert res.steps == 1_000_000
    err = max(orthonormality_error(R) for R in res.R)
    # R <- R_l R(dtheta) with an exactly orthonormal Rodrigues increment (to round-off):
    # each product adds ~ a few eps (2.2e-16) to |R^T R - I| and nothing pulls it back, so
    # the worst case grows linearly, 1e6 * ~4.5 eps = 1e-9; a random walk gives ~1e-13.
    # Measured 2.5e-13 (random-walk-like) in 0.17 s; the bound is the linear worst case.
    assert err < 1e-9, err
    e, L = invariants(res)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-4              # measured 1.5e-5 over 1000 s
