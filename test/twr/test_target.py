"""Targets from the shipped bags and CSV files, and the padded record around the window."""
import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.io.csv_io import write_arms_csv, write_table_csv
from nposts_sim.rig.layout import rig_layout
from nposts_sim.twr.plant import parse_channels
from nposts_sim.twr.target import load_target, window_record

from pathlib import Path
BAG = Path(__file__).resolve().parents[2] / "bags" / "shake_70mm_1.0hz"
ARM_CHANNELS, POST_CHANNELS = rig_layout().arm_joints, rig_layout().post_joints   # the bag's rig


def test_channel_lists():
    assert parse_channels("arms") == list(ARM_CHANNELS)
    assert parse_channels("posts,road_arm_L1") == list(POST_CHANNELS) + ["road_arm_L1"]
    for bad in ("post_L7", "arms,road_arm_L1", ""):
        with pytest.raises(InputError):
            parse_channels(bad)


def test_bag_arm_target_is_a_deviation_from_rest_in_rad(tmp_path):
    t = load_target(BAG, list(ARM_CHANNELS))
    assert t.y.shape == (3076, 12) and t.t[1] == pytest.approx(1 / 205.0)
    assert np.abs(np.median(t.y[:51], axis=0)).max() < 1e-12       # rest subtracted
    pp = t.y.max(0) - t.y.min(0)
    assert np.all((pp > np.radians(3)) & (pp < np.radians(20)))    # a 70 mm shake, rad
    assert "/lab/road_arm_states" in t.source
    # the same angles through the project's arms CSV (degrees on disk) give the same target
    from nposts_sim.io.bags import read_rig_bag
    s = read_rig_bag(BAG).lab_arms
    write_arms_csv(tmp_path / "arms.csv", s.t - s.t[0], s.position)
    tc = load_target(tmp_path / "arms.csv", list(ARM_CHANNELS))
    assert np.allclose(tc.y, t.y, atol=1e-12)
    with pytest.raises(InputError, match="no post channels"):
        load_target(tmp_path / "arms.csv", ["post_L1"])


def test_post_csv_target(tmp_path):
    tt = np.arange(0, 4, 1 / 205.0)
    z = 0.02 * np.sin(2 * np.pi * tt)[:, None] * np.ones(12)
    write_table_csv(tmp_path / "p.csv", ["t_s"] + [f"{p[5:]}_mm" for p in POST_CHANNELS],
                    np.column_stack([tt, 1e3 * z]))
    t = load_target(tmp_path / "p.csv", ["post_L1", "post_R6"])
    assert np.allclose(t.y, z[:, :2], atol=1e-12)


def test_record_layout_and_window_errors():
    t = load_target(BAG, ["road_arm_L1"])
    rec = window_record(t, 4.0, 10.0, lead_s=1.0, pre_s=1.0, post_s=2.0)
    c = rec.core
    assert c.stop - c.start == 6 * 205 + 1 and rec.t_core0 == pytest.approx(4.0)
    assert np.allclose(rec.r[c, 0], t.y[820:2051, 0])
    assert np.all(rec.r[:205] == 0) and np.all(rec.r[-410:] == 0)
    lead = rec.r[205:c.start, 0] / t.y[615:820, 0]
    assert np.all(np.diff(lead) > 0) and 0 < lead[0] < 0.01 and lead[-1] > 0.99
    for t0, t1, msg in ((10, 40, "outside"), (5, 4, "after"), (4, 4.5, "shorter")):
        with pytest.raises(InputError, match=msg):
            window_record(t, t0, t1)
