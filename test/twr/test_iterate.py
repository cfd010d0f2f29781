"""The iteration loop on analytic linear plants: convergence, divergence, envelope."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.rig.envelope import Envelope
from nposts_sim.twr.frf import FRF
from nposts_sim.twr.iterate import IterationSettings, identify_plant, iterate
from nposts_sim.twr.plant import LinearPlant, rig_like_plant
from nposts_sim.twr.signals import random_drive
from nposts_sim.twr.target import Record

FS = 205.0
CH = [f"y{i}" for i in range(12)]


def _record(plant, seconds=12.0, rms=0.01, seed=5, f_hi=8.0):
    """A reachable target: the plant's own response to a band-limited drive, padded with rest."""
    n = int(seconds * FS)
    y = plant.play(random_drive(n, 12, FS, rms, 0.5, f_hi, seed=seed))
    r = np.concatenate([np.zeros((205, 12)), y, np.zeros((410, 12))])
    return Record(r, slice(205, 205 + n), 0.0, FS)


@pytest.fixture(scope="module")
def plant_and_frf():
    p = rig_like_plant()
    frf, _, _, _ = identify_plant(p, IterationSettings(id_rms_m=0.003))
    return p, frf


def test_converges_on_the_linear_plant_within_the_stated_iterations(plant_and_frf):
    # Per iteration the error shrinks by about |1 - alpha| + alpha * (FRF error ~ 2-5 %)
    # = 0.32; from about 5 % at iteration 1, 1 % is reached at iteration 3 (measured);
    # 4 allows one iteration of margin.
    p, frf = plant_and_frf
    res = iterate(p, _record(p), CH, IterationSettings(alpha=0.7, tol=0.01, max_iter=4), frf=frf)
    assert res.status == "converged", res.message
    errs = [it["max_rel_rms_error"] for it in res.iterations]
    assert len(errs) <= 4 and errs[-1] < 0.01
    assert all(b < 0.5 * a for a, b in zip(errs, errs[1:]))     # monotone, at least 2x per step
    assert "converged at iteration" in res.message


def test_alpha_above_two_diverges_and_is_stopped_with_the_iteration_and_channel(plant_and_frf):
    # e_{k+1} = (1 - alpha H G) e_k with H G ~ I: |1 - 2.5| = 1.5 growth per iteration.
    p, frf = plant_and_frf
    res = iterate(p, _record(p), CH, IterationSettings(alpha=2.5, tol=0.001, max_iter=10), frf=frf)
    assert res.status == "diverged"
    assert "diverged at iteration 3" in res.message and "channel y" in res.message
    assert len(res.iterations) == 3 and len(res.drives) == 3      # results so far are kept
    assert res.best == 0                                          # the first drive was best
    errs = [it["max_rel_rms_error"] for it in res.iterations]
    assert errs[2] > errs[1] > errs[0]


def test_an_identity_plant_converges_in_one_iteration():
    # The ideal-post case (post targets on prescribed posts): H = I, so u_1 = G r and the
    # error is the Tikhonov shrink. Channels are weighted by 1/rms(target), so the weighted
    # H is diag(w), s_max = max(w), and channel j keeps the error
    # b_j = beta^2 (w_max/w_j)^2 / (1 + beta^2 (w_max/w_j)^2)  (0.25 % for equal weights).
    # On top of it: the drive's 0.25 s end tapers cut the long tails that the hard band
    # edge at 0.3 Hz rings with; measured up to 7 % more than b_j, bound 10 %.
    p = LinearPlant(np.eye(12), [], FS)
    rec = _record(p)
    res = iterate(p, rec, CH, IterationSettings(tol=0.01, max_iter=5))
    assert res.status == "converged" and len(res.iterations) == 1
    w = 1 / np.sqrt(np.mean(rec.r[rec.core] ** 2, axis=0))
    q = 0.05 ** 2 * (w.max() / w) ** 2
    got = np.array([res.iterations[0]["rel_rms_error"][c] for c in CH])
    assert np.all(got >= q / (1 + q) * (1 - 1e-6)) and np.all(got <= 1.10 * q / (1 + q))


def test_a_drive_beyond_the_stroke_is_scaled_with_a_warning():
    p = LinearPlant(np.eye(12), [], FS)
    p.envelope = Envelope(0.150, 1.0, 30.0)
    rec = _record(p, rms=0.08, f_hi=1.0)     # needs peaks near 0.25 m > 0.15 m stroke
    res = iterate(p, rec, CH, IterationSettings(tol=0.01, max_iter=2))
    assert any("to stay in the envelope (post" in w for w in res.warnings)
    for it in res.iterations:
        assert max(it["drive_peak_m"].values()) <= 0.95 * 0.150 + 1e-12
        assert it["drive_peak_speed_mps"] <= 0.95 * 1.0 + 1e-12
        assert it["drive_peak_accel_mps2"] <= 0.95 * 30.0 + 1e-12
        assert it["drive_scale"] < 1.0
    assert res.status != "converged"


def test_bad_settings_are_input_errors():
    for kw in ({"alpha": 0.0}, {"alpha": -1}, {"tol": 0}, {"max_iter": 0}, {"f_lo": 30.0},
               {"frf_update": "broyden"}, {"secant_min_frac": 0.0}, {"secant_min_frac": 1.0}):
        with pytest.raises(InputError):
            IterationSettings(**kw).check()


def _exact_frf(p, scale=1.0, phase_deg=0.0, f_lo=1.0, f_hi=5.0):
    """The plant's exact FRF on the Welch grid, optionally scaled everywhere and with a phase
    error on the lines in [f_lo, f_hi] (a deliberately wrong starting FRF)."""
    f = np.fft.rfftfreq(1024, 1 / FS)
    ph = np.where((f >= f_lo) & (f <= f_hi), np.exp(1j * np.deg2rad(phase_deg)), 1.0)
    H = scale * p.frf(f) * ph[:, None, None]
    return FRF(f, H, np.ones((f.size, 12)), 35, 1024, FS)


def test_secant_update_recovers_from_a_wrong_frf_in_fewer_iterations():
    # Start from H x 0.6 with a 30 deg phase error on 1-5 Hz. Without an update the error
    # factor per iteration on those lines is |1 - alpha e^{-j30deg} / 0.6| = 0.58 (0.17 on the
    # others), so from 92 % at iteration 1 the 1 % tolerance needs about 9 iterations
    # (measured 10). The secant update corrects H along each iteration's drive change
    # (measured: 6 iterations). Bounds: none >= 9 (the linear rate), secant <= 7 (one
    # iteration of margin) and at least 2 fewer than none.
    p = rig_like_plant()
    rec = _record(p)
    wrong = _exact_frf(p, scale=0.6, phase_deg=30.0)
    n_it = {}
    for up in ("none", "secant"):
        res = iterate(p, rec, CH, IterationSettings(alpha=0.7, tol=0.01, max_iter=15, frf_update=up),
                      frf=wrong)
        assert res.status == "converged", (up, res.message)
        n_it[up] = len(res.iterations)
        if up == "secant":      # updates from iteration 2 on, on most in-band lines
            assert "frf_lines_updated" not in res.iterations[0]
            assert all(it["frf_lines_updated"] > 50 for it in res.iterations[1:-1])
        else:
            assert all("frf_lines_updated" not in it for it in res.iterations)
    assert n_it["none"] >= 9 and n_it["secant"] <= 7 and n_it["secant"] <= n_it["none"] - 2, n_it


@pytest.mark.parametrize("which", ["exact", "identified"])
def test_secant_update_does_no_harm_on_a_good_frf(plant_and_frf, which):
    # With the exact FRF (or the H1 estimate, 2-5 % off) the update only refits H along dU
    # where it already nearly holds. Tolerance 0.05 % is near the floor both reach (Tikhonov
    # shrink and the drive tapers), so the update runs for several iterations (measured:
    # 6 and 7 iterations, the same with and without; errors within 2 % of each other).
    # Bounds: same count or fewer, every iteration's error within 1.1 x of no update.
    p, frf = plant_and_frf
    F = _exact_frf(p) if which == "exact" else frf
    rec = _record(p)
    res = {up: iterate(p, rec, CH, IterationSettings(alpha=0.7, tol=0.0005, max_iter=12, frf_update=up),
                       frf=F) for up in ("none", "secant")}
    assert res["none"].status == "converged" and res["secant"].status == "converged"
    en = [it["max_rel_rms_error"] for it in res["none"].iterations]
    es = [it["max_rel_rms_error"] for it in res["secant"].iterations]
    assert len(es) <= len(en)
    assert all(b <= 1.1 * a for a, b in zip(en, es)), (en, es)
    assert sum(it.get("frf_lines_updated", 0) > 0 for it in res["secant"].iterations) >= 3
