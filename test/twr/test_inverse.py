"""The Tikhonov-regularised inverse FRF and its band limit."""
import numpy as np

from nposts_sim.twr.frf import FRF
from nposts_sim.twr.inverse import InverseFRF


def _frf(H, f):
    return FRF(f, H, np.ones(H.shape[:2]), 40, 1024, 205.0)


def test_inverse_of_a_well_conditioned_frf_and_zero_outside_the_band():
    f = np.linspace(0, 102.5, 513)
    rng = np.random.default_rng(0)
    A = np.eye(12) + 0.2 * rng.standard_normal((12, 12))
    H = np.repeat(A[None].astype(complex), f.size, axis=0)
    inv = InverseFRF(_frf(H, f), 0.3, 20.0, beta=0.0)
    G = inv.matrices(f)
    inside = (f >= 0.3) & (f <= 20.0)
    assert np.allclose(G[inside] @ H[inside], np.eye(12), atol=1e-10)
    assert np.all(G[~inside] == 0)


def test_tikhonov_attenuates_directions_weaker_than_beta_times_the_strongest():
    f = np.array([1.0, 2.0])
    H = np.zeros((2, 2, 2), complex)
    H[:, 0, 0], H[:, 1, 1] = 1.0, 1e-3
    beta = 0.05
    G = InverseFRF(_frf(H, f), 0.3, 20.0, beta=beta).matrices(f)
    lam = beta ** 2
    assert np.allclose(G[:, 0, 0], 1 / (1 + lam))           # strong direction: ~inverted
    assert np.allclose(G[:, 1, 1], 1e-3 / (1e-6 + lam))       # weak one: 0.4, not 1000
    assert np.allclose(G[:, 0, 1], 0) and np.allclose(G[:, 1, 0], 0)


def test_apply_inverts_a_pure_gain_on_a_band_limited_record():
    from nposts_sim.twr.signals import band_limit
    f = np.fft.rfftfreq(1024, 1 / 205.0)
    H = np.repeat((2.0 * np.eye(3))[None].astype(complex), f.size, axis=0)
    inv = InverseFRF(_frf(H, f), 0.3, 20.0, beta=0.0)
    rng = np.random.default_rng(1)
    r = band_limit(rng.standard_normal((4000, 3)), 205.0, 0.5, 15.0)
    assert np.allclose(inv.apply(r, 205.0), r / 2.0, atol=1e-12)


def test_secant_update_meets_the_secant_equation_on_the_updated_lines_only():
    # Broyden rank-one update per line: afterwards H dU = dY exactly (up to round-off, 1e-9
    # relative) where |dU| >= min_frac x its in-band maximum; H is unchanged elsewhere (lines
    # below the threshold and out of band) and on directions orthogonal to dU; G is the
    # Tikhonov inverse of the updated H.
    fs, n = 205.0, 2048
    fw = np.fft.rfftfreq(1024, 1 / fs)
    rng = np.random.default_rng(3)
    A = np.eye(12) + 0.2 * rng.standard_normal((12, 12))
    H0 = np.repeat(A[None].astype(complex), fw.size, axis=0)
    inv = InverseFRF(_frf(H0, fw), 0.3, 20.0, beta=0.05, weights=rng.uniform(0.5, 2.0, 12))
    f = np.fft.rfftfreq(n, 1 / fs)
    before = inv.H_on_grid(n, fs).copy()
    du = rng.standard_normal((n, 12))
    spec = np.fft.rfft(du, axis=0)
    spec[(f > 5.0) & (f < 8.0)] *= 1e-3          # a stretch of lines with |dU| below 2 %
    du = np.fft.irfft(spec, n=n, axis=0)
    Htrue = A + 0.3 * rng.standard_normal((12, 12))
    dy = du @ Htrue.T
    upd = inv.secant_update(du, dy, fs, min_frac=0.02)
    band = (f >= 0.3) & (f <= 20.0)
    low = (f > 5.0) & (f < 8.0)
    assert upd[band & ~low].all() and not upd[low].any() and not upd[~band].any()
    H = inv.H_on_grid(n, fs)
    dU, dY = np.fft.rfft(du, axis=0), np.fft.rfft(dy, axis=0)
    got = np.einsum("foi,fi->fo", H[upd], dU[upd])
    assert np.abs(got - dY[upd]).max() <= 1e-9 * np.abs(dY[upd]).max()
    assert np.array_equal(H[~upd], before[~upd])
    # a direction orthogonal to dU on each updated line keeps its response
    v = rng.standard_normal((upd.sum(), 12)) + 0j
    v -= (np.einsum("fi,fi->f", dU[upd].conj(), v) / np.einsum("fi,fi->f", dU[upd].conj(), dU[upd]))[:, None] * dU[upd]
    assert np.allclose(np.einsum("foi,fi->fo", H[upd], v), np.einsum("foi,fi->fo", before[upd], v), atol=1e-10)
    G = inv.prepare(n, fs)[2]
    assert np.allclose(G, inv.matrices(f, H), atol=1e-12)
