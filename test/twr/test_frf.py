"""H1 identification against analytic MIMO plants with known FRFs."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.twr.frf import identify
from nposts_sim.twr.plant import LinearPlant, rig_like_plant
from nposts_sim.twr.signals import random_drive

FS = 205.0


def _drive(seconds, seed=0):
    return random_drive(int(seconds * FS), 12, FS, 0.003, 0.3, 20.0, seed=seed)


def _line_errors(frf, plant):
    Hx = plant.frf(frf.f)
    band = (frf.f >= 0.3) & (frf.f <= 20.0)
    rel = np.linalg.norm(frf.H - Hx, axis=(1, 2)) / np.linalg.norm(Hx, axis=(1, 2))
    return rel[band], frf.coherence[band]


def test_a_static_coupled_plant_is_recovered_exactly_with_coherence_one():
    # y = D u has no dynamics, so no leakage: H1 is exact up to rounding on every line.
    rng = np.random.default_rng(3)
    D = np.eye(12) + 0.3 * rng.standard_normal((12, 12))
    p = LinearPlant(D, [], FS)
    u = _drive(90)
    frf = identify(u, p.play(u), FS, 1024)
    rel, coh = _line_errors(frf, p)
    assert rel.max() < 1e-9
    assert coh.min() > 1 - 1e-9


def test_a_dynamic_mimo_plant_is_recovered_within_the_estimators_variance():
    # Noiseless linear plant: the only error is Hann-window leakage around the modes, which
    # acts as noise (it lowers the coherence slightly) and averages out as 1/sqrt(averages).
    p = rig_like_plant()
    f90 = identify(_drive(90), p.play(_drive(90)), FS, 1024)
    rel90, coh90 = _line_errors(f90, p)
    # measured: coherence min 0.987, median line error 1.0 %, max 6.4 % (35 averages)
    assert coh90.min() > 0.97
    assert np.median(rel90) < 0.02 and rel90.max() < 0.10
    u = _drive(360, seed=1)
    f360 = identify(u, p.play(u), FS, 1024)
    rel360, _ = _line_errors(f360, p)
    # 4x the averages (35 -> 143): a variance halves its standard deviation (ratio 0.5);
    # a bias would not shrink. Measured ratio about 0.45.
    ratio = np.median(rel360) / np.median(rel90)
    assert 0.3 < ratio < 0.7, ratio


def test_too_few_averages_for_twelve_inputs_is_an_input_error():
    u = _drive(10)
    with pytest.raises(InputError, match="Welch averages"):
        identify(u, u, FS, 1024)
