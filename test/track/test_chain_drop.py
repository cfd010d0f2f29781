"""The shoe chain (`track_chain:`, nposts_sim/track/chain.py) dropped on terrain.

Hand values (config/track.yaml): shoe m = 17 kg, ground face 0.152 x 0.38 m with 3 x 4 points,
contact rule sized for W = 5000 N at delta = 2 mm (core.contact.patch_parameters): per point
k_p A = W / (12 delta), so a shoe resting on its own weight sinks by
    d_static = m g / (12 k_p A) = m g delta / W = 17 x 9.81 x 0.002 / 5000 = 6.671e-5 m.
"""
import numpy as np
import pytest

from nposts_sim import Simulator, load_scene
from nposts_sim.track.chain import G, track_data

N = 10
DATA = track_data()
M_SHOE = float(DATA["shoe"]["mass_kg"])
PITCH = float(DATA["shoe"]["pitch_m"])
THICK = float(DATA["shoe"]["thickness_m"])
GC = DATA["ground_contact"]
D_STATIC = M_SHOE * G * float(GC["deflection_m"]) / float(GC["design_load_N"])
K_PIN = float(DATA["pin"]["stiffness_N_per_m"])   # YAML 1.1 reads 2.0e7 as a string


def drop(terrain, duration):
    scene = load_scene({"track_chain": {"shoes": N, "start": 0.0, "terrain": terrain}})
    res = Simulator(scene).run(duration, 200.0)
    shoes = [i for i, n in enumerate(res.body_names) if n.startswith("shoe")]
    return scene, res, shoes


@pytest.fixture(scope="module")
def flat():
    return drop({"profile": "flat"}, 1.0)


@pytest.fixture(scope="module")
def step():
    return drop({"profile": "step", "at": 0.76, "height": 0.05}, 2.0)


def test_hand_value():
    assert D_STATIC == pytest.approx(6.671e-5, rel=1e-3)


def test_flat_drop_settles_at_rest(flat):
    _, res, shoes = flat
    assert len(shoes) == N
    # the chain falls 20 mm and hits at 0.63 m/s; the contact's zeta 0.1 at k_eff = W / delta
    # (omega = 384 rad/s) decays in 1 / (zeta omega) = 0.026 s, so 1 s is ~40 decay times:
    # at rest means below 1 mm/s and 0.01 rad/s (measured 3e-5 m/s)
    assert np.abs(res.v[-1, shoes]).max() < 1e-3
    assert np.abs(res.w[-1, shoes]).max() < 1e-2
    # every shoe's ground face sinks by the static value; 1 %: the damping force of the
    # residual motion (c_eff v = 1.3e3 N s/m x 1e-3 m/s = 1.3 N of 167 N = 0.8 %) at most
    face = res.x[-1, shoes, 2] - 0.5 * THICK
    np.testing.assert_allclose(-face, D_STATIC, rtol=0.01)
    # level and straight: the shoes stay where they fell in x (no net tangential force)
    np.testing.assert_allclose(res.x[-1, shoes, 0], res.x[0, shoes, 0], atol=1e-4)


def test_flat_drop_energy_balance(flat):
    _, res, _ = flat
    # |energy ratio - 1| over the whole drop; 2e-3: the trapezoid rule's error on the impact
    # (one contact period is 16 ms, ~120 steps; measured 7.5e-4); the scene's health bound
    # (solver energy_bound) is 0.05
    assert np.abs(res.energy_ratio - 1.0).max() < 2e-3
    # the energy went somewhere: the drop's m g h (20 mm) was dissipated, not kept
    assert res.energy["dissipated"][-1] == pytest.approx(N * M_SHOE * G * 0.02, rel=0.05)


def test_step_drop_drapes(step):
    _, res, shoes = step
    z = res.x[-1, shoes, 2] - 0.5 * THICK
    x = res.x[-1, shoes, 0]
    low, high = x < 0.76 - 0.3, x > 0.76 + 0.2
    assert low.sum() >= 2 and high.sum() >= 2
    # shoes on both levels: resting on them within 10 static sinkings (these shoes also carry
    # part of the draped shoes' weight through the pins)
    np.testing.assert_allclose(z[low], 0.0, atol=10 * D_STATIC)
    np.testing.assert_allclose(z[high], 0.05, atol=10 * D_STATIC)
    # the shoes between hang over the edge: their face centres between the lower level and
    # the upper one plus half a pitch (a shoe resting on the edge, tilted by its draped
    # neighbour; measured 0.018 .. 0.054 m), and some lower than the upper level (draped)
    mid = ~(low | high)
    assert np.all((z[mid] > -1e-3) & (z[mid] < 0.05 + 0.5 * PITCH))
    assert np.sum(z[mid] < 0.05 - 0.01) >= 2
    # settling: 2 s after the drop below 5 mm/s (measured 0.75 mm/s; the draped chain's
    # swinging is damped by the contact friction only), and ten times slower than at 1 s
    k1 = np.searchsorted(res.t, 1.0)
    assert np.abs(res.v[-1, shoes]).max() < 5e-3
    assert np.abs(res.v[-1, shoes]).max() < 0.1 * np.abs(res.v[k1, shoes]).max()


def test_step_drop_pins_within_their_gap_bound(step):
    _, res, _ = step
    # at rest no pin carries more than the whole chain's weight: gap < N m g / k_pin
    # (8.3e-5 m; measured 4e-6); during the drop, edge impacts included, below 0.5 mm,
    # 0.3 % of the pitch (measured 0.21 mm)
    assert res.max_joint_gap[-1] < N * M_SHOE * G / K_PIN
    assert res.max_joint_gap.max() < 5e-4
    # energy balance through the edge impacts: 0.02 (measured 0.0085; health bound 0.05)
    assert np.abs(res.energy_ratio - 1.0).max() < 0.02


def test_rig_scene_has_nothing_of_the_track():
    rig = load_scene("rig_default")
    assert not any(b["name"].startswith("shoe") for b in rig["bodies"])
    c = rig["contact"]
    assert all("wheel" in m and "patch" not in m for m in c["masters"])
    assert all("profile" not in s for s in c["slaves"])
    assert "track_chain" not in rig


@pytest.mark.parametrize("terrain", [
    {"profile": "bump", "at": 0.5, "height": 0.05, "length_x": 0.5},
    {"profile": "ditch", "at": 0.5, "depth": 0.1, "ditch_width": 0.4},
    {"profile": "iso8608", "road_class": "c", "seed": 1},
    {"profile": "step", "at": 0.76, "height": -0.05},
], ids=lambda t: t["profile"] + ("_down" if t.get("height", 1) < 0 else ""))
def test_drop_on_every_profile_comes_to_rest_on_the_surface(terrain):
    _, res, shoes = drop(terrain, 2.0)
    # at rest 2 s after the drop (bound as for the step; measured 5e-6 .. 6e-4 m/s)
    assert np.abs(res.v[-1, shoes]).max() < 5e-3
    # energy balance within 0.02 through the edge impacts (measured 0.0024 .. 0.009)
    assert np.abs(res.energy_ratio - 1.0).max() < 0.02
    # no point sinks far: the 0.63 m/s impact on k_eff = 2.5e6 N/m goes 1.6 mm deep on a
    # whole face, about 3x that on an edge; 5 mm during the drop (measured 2.0 .. 4.8 mm)
    # and 1 mm at rest, where a shoe on an edge carries its share on a row of points
    # (measured 0.21 .. 0.43 mm)
    assert res.max_penetration.max() < 5e-3
    assert res.max_penetration[-1] < 1e-3
    z = res.x[-1, shoes, 2] - 0.5 * THICK
    x = res.x[-1, shoes, 0]
    if terrain["profile"] == "bump":          # a shoe rests on the crest (at + length_x / 2)
        k = np.argmin(np.abs(x - 0.75))
        assert z[k] == pytest.approx(0.05, abs=2e-3)
    if terrain["profile"] == "ditch":         # 0.4 m wide, 2.6 pitches: a shoe reaches the bottom
        assert z.min() == pytest.approx(-0.1, abs=1e-3)
    if terrain["profile"] == "step":          # the step down: the far shoes on the lower level
        np.testing.assert_allclose(z[x > 0.96], -0.05, atol=10 * D_STATIC)
