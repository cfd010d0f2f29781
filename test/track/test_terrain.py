"""Terrain profiles (nposts_sim/track/terrain.py) and their polygon strips
(core/contact/geometry.profile_strips), patch points and the patch contact rule."""
import numpy as np
import pytest

from nposts_sim.core.contact import patch_parameters, patch_points, profile_strips
from nposts_sim.rig.road_input import iso8608_profile
from nposts_sim.scene import SceneError, load_scene
from nposts_sim.scene.checks import Reader
from nposts_sim.track.terrain import max_height, terrain_profile


def profile(**kw):
    r = Reader(kw, "terrain")
    out = terrain_profile(r)
    r.done()
    return out


def test_flat_step_ditch_vertices():
    x, z = profile(profile="flat", start=-1.0, length=4.0)
    assert x.tolist() == [-1.0, 3.0] and z.tolist() == [0.0, 0.0]
    x, z = profile(profile="step", at=1.0, height=0.1)
    assert x.tolist() == [-1.0, 1.0, 1.0, 5.0] and z.tolist() == [0.0, 0.0, 0.1, 0.1]
    x, z = profile(profile="ditch", at=1.0, depth=0.3, ditch_width=0.5)
    assert x.tolist() == [-1.0, 1.0, 1.0, 1.5, 1.5, 5.0]
    assert z.tolist() == [0.0, 0.0, -0.3, -0.3, 0.0, 0.0]


def test_bump_is_one_minus_cosine():
    x, z = profile(profile="bump", at=1.0, height=0.08, length_x=0.6, spacing=0.01)
    inner = (x > 1.0) & (x < 1.6)
    np.testing.assert_allclose(z[inner], 0.04 * (1 - np.cos(2 * np.pi * (x[inner] - 1.0) / 0.6)), atol=1e-15)
    assert z.max() == pytest.approx(0.08, abs=1e-15)        # the vertex at the bump's middle
    assert z[0] == z[-1] == 0.0 and np.all(np.diff(x) >= 0)


def test_iso8608_reuses_the_road_generator_and_is_seeded():
    x, z = profile(profile="iso8608", road_class="d", seed=3, length=10.0, spacing=0.05)
    h, _, _ = iso8608_profile("d", 3, 10.0)(x - x[0])
    np.testing.assert_allclose(z, h - h[0], atol=1e-15)
    assert np.allclose(profile(profile="iso8608", road_class="d", seed=3, length=10.0, spacing=0.05)[1], z)
    assert not np.allclose(profile(profile="iso8608", road_class="d", seed=4, length=10.0, spacing=0.05)[1], z)
    # class D: Gd(n0) = 256e-6 m^3; the band's RMS is centimetres, not zero or metres
    assert 0.005 < np.std(z) < 0.2


def test_profile_strips_normals_and_cover():
    s = profile_strips([0.0, 1.0, 1.0, 2.0], [0.0, 0.0, 0.2, 0.2], width=0.5, n_y=2)
    assert len(s.polys) == 6
    # flat, riser (faces -x: the side a chain climbing in +x meets), flat
    np.testing.assert_allclose(s.normals[[0, 2, 4]], [[0, 0, 1], [-1, 0, 0], [0, 0, 1]], atol=1e-15)
    assert s.verts[:, 1].min() == -0.25 and s.verts[:, 1].max() == 0.25
    with pytest.raises(ValueError):
        profile_strips([0.0, -1.0], [0.0, 0.0], 1.0)


def test_max_height_sees_both_levels_of_a_wall():
    x, z = [0.0, 1.0, 1.0, 2.0], [0.0, 0.0, 0.3, 0.3]
    assert max_height(x, z, 0.2, 0.8) == 0.0
    assert max_height(x, z, 0.5, 1.0) == 0.3
    assert max_height(x, z, 0.5, 1.5) == 0.3


def test_patch_rule_carries_the_load_at_the_deflection():
    pts, area = patch_points(0.152, 0.38, 3, 4, z=-0.025)
    assert len(pts) == 12 and np.all(pts[:, 2] == -0.025)
    assert area.sum() == pytest.approx(0.152 * 0.38, rel=1e-12)
    assert np.abs(pts[:, 0]).max() < 0.076 and np.abs(pts[:, 1]).max() < 0.19
    par = patch_parameters(area=area.sum(), load=5000.0, deflection=0.002, zeta=0.1, mass=17.0,
                           s_p=0.2, mu=0.6, stick=1e-3)
    assert np.sum(par["k_p"] * area * 0.002) == pytest.approx(5000.0, rel=1e-12)
    assert par["k_eff"] == pytest.approx(5000.0 / 0.002, rel=1e-12)


@pytest.mark.parametrize("terrain, key, words", [
    ({"profile": "hill"}, "track_chain.terrain.profile", "must be one of"),
    ({"profile": "bump", "length_x": 1.0}, "track_chain.terrain.height", "missing"),
    ({"profile": "bump", "height": -0.1, "length_x": 1.0}, "track_chain.terrain.height", "positive"),
    ({"profile": "bump", "height": 0.1, "length_x": 9.0}, "track_chain.terrain.length_x", "beyond"),
    ({"profile": "step", "height": 0.0}, "track_chain.terrain.height", "nonzero"),
    ({"profile": "step", "height": 0.1, "at": 20.0}, "track_chain.terrain.at", "inside"),
    ({"profile": "ditch", "depth": 0.2, "ditch_width": 9.0}, "track_chain.terrain.ditch_width", "beyond"),
    ({"profile": "iso8608", "road_class": "z"}, "track_chain.terrain.road_class", "must be one of"),
    ({"profile": "iso8608", "seed": -1}, "track_chain.terrain.seed", ""),
    ({"profile": "flat", "slope": 0.1}, "track_chain.terrain", "slope"),
    ({"profile": "flat", "length": 0.5}, "track_chain.shoes", "beyond the terrain"),
])
def test_bad_profile_options_give_one_line_errors(terrain, key, words):
    with pytest.raises(SceneError) as e:
        load_scene({"track_chain": {"shoes": 4, "terrain": terrain}})
    msg = str(e.value)
    assert "\n" not in msg and key in msg and words in msg, msg
