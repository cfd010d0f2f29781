"""The rig layout follows config/rig.yaml for any number of stations: a 4-station rig (8 posts)
gives 8 posts everywhere that asks the layout; a malformed rig file is one line naming the key."""
import shutil

import numpy as np
import pytest
import yaml

from nposts_sim.errors import InputError
from nposts_sim.paths import config_dir
from nposts_sim.rig.layout import rig_layout


@pytest.fixture
def four_station_rig(tmp_path, monkeypatch):
    dst = tmp_path / "config"
    shutil.copytree(config_dir(), dst)
    d = yaml.safe_load((dst / "rig.yaml").read_text())
    d["stations"]["pivot_x_m"] = [1.8, 0.6, -0.6, -1.8]
    d["pans"]["kinds"] = ["stops", "flat", "flat", "stops"]
    d["post_order"] = ["L1", "L2", "L3", "L4", "R1", "R2", "R3", "R4"]
    d["sample_rate_hz"] = 100.0
    (dst / "rig.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
    monkeypatch.setenv("NPOSTS_CONFIG_DIR", str(dst))
    yield dst
    rig_layout.cache_clear()


def test_a_four_station_rig_has_eight_posts_everywhere(four_station_rig):
    from nposts_sim.compare.metrics import arm_labels, left_right_asymmetry_pct
    from nposts_sim.io import bags
    from nposts_sim.io.csv_io import arms_header
    from nposts_sim.rig.envelope import CommandShaper
    from nposts_sim.rig.excitations import pitch_gains, sample_times
    from nposts_sim.twr.plant import parse_channels

    lay = rig_layout()
    assert lay.n_posts == 8 and lay.stations_per_side == 4 and lay.sample_rate_hz == 100.0
    assert lay.post_joints == tuple(f"post_{s}{i}" for s in "LR" for i in range(1, 5))
    assert lay.pairs == ((0, 4), (1, 5), (2, 6), (3, 7))
    assert lay.pan_kind == ("stops", "flat", "flat", "stops") * 2
    # pans equally spaced: front +1, rear -1, the middle two at +-1/3 (rounding of x only: 1e-15)
    np.testing.assert_allclose(pitch_gains(lay.pan_x), [1, 1 / 3, -1 / 3, -1] * 2, rtol=0, atol=1e-15)
    assert arms_header() == ("t_s",) + tuple(f"{p}_deg" for p in lay.post_order)
    assert bags.POST_NAMES == lay.post_joints and bags.ARM_NAMES[-1] == "road_arm_R4"
    assert arm_labels() == lay.post_order
    assert left_right_asymmetry_pct(np.ones(8)) == 0.0
    assert CommandShaper(lay.envelope, 0.01).n == 8
    assert parse_channels("posts") == list(lay.post_joints)
    from nposts_sim.rig.excitations import harmonic_run
    assert sample_times(harmonic_run("shake", 0.01, 1.0, 10.0, 2.0))[1] == 1 / 100.0


@pytest.mark.parametrize("change, key", [
    (lambda d: d["stations"].update(pivot_x_m=[1.0, 0.0]), "post_order"),      # 2 stations, 12 names
    (lambda d: d["pans"].update(kinds=["stops"] * 5), "pans.kinds"),
    (lambda d: d["envelope"].pop("speed_mps"), "envelope.speed_mps"),
    (lambda d: d["arm"].update(length_mm=405), "arm.length_mm"),                # unknown key
    (lambda d: d["stations"].update(pivot_x_m=list(reversed(d["stations"]["pivot_x_m"]))),
     "post_order|stations.pivot_x_m"),
])
def test_a_malformed_rig_file_names_the_key(tmp_path, change, key):
    d = yaml.safe_load((config_dir() / "rig.yaml").read_text())
    change(d)
    p = tmp_path / "rig.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(InputError, match=rf"rig.yaml: ({key})") as e:
        rig_layout(p)
    assert "\n" not in str(e.value)


def test_each_station_names_its_suspension_joint_and_unit():
    # a vehicle may mix suspensions (rig/strut.py: one entry per station): the joint names and
    # the display units follow each station, both sides alike; SI in, deg / mm out
    lay = rig_layout().with_suspension(["strut"] + ["trailing_arm"] * 5)
    assert lay.arm_joints[:2] == ("strut_L1", "road_arm_L2") and lay.arm_joints[6] == "strut_R1"
    assert lay.is_strut.tolist() == ([True] + [False] * 5) * 2
    q = np.full(12, 0.5)
    v, units = lay.display(q)
    assert units[0] == "mm" and units[1] == "deg" and v[0] == 500.0 and v[1] == np.degrees(0.5)
    assert rig_layout().arm_joints == rig_layout().names("road_arm_")


def test_pan_kinds_may_differ_between_the_sides(tmp_path):
    # a rig whose left and right pans differ: pans.kinds per side, post order left then right
    d = yaml.safe_load((config_dir() / "rig.yaml").read_text())
    left = ["stops", "flat", "stops", "stops", "flat", "stops"]
    d["pans"]["kinds"] = {"left": left, "right": ["flat"] * 6}
    p = tmp_path / "rig.yaml"
    p.write_text(yaml.safe_dump(d))
    assert rig_layout(p).pan_kind == tuple(left) + ("flat",) * 6
    d["pans"]["kinds"] = {"left": left, "right": ["flat"] * 5}
    p.write_text(yaml.safe_dump(d) + "\n")        # another size: read again
    with pytest.raises(InputError, match=r"pans\.kinds\.right: expected 6 entries"):
        rig_layout(p)
    d["pans"]["kinds"] = {"left": left, "rigth": left}
    p.write_text(yaml.safe_dump(d) + "\n\n")
    with pytest.raises(InputError, match=r"pans\.kinds\.rigth: unknown key"):
        rig_layout(p)
    rig_layout.cache_clear()
