"""The iteration loop on analytic linear plants: convergence, divergence, envelope."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.rig.envelope import Envelope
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
    for kw in ({"alpha": 0.0}, {"alpha": -1}, {"tol": 0}, {"max_iter": 0}, {"f_lo": 30.0}):
        with pytest.raises(InputError):
            IterationSettings(**kw).check()
