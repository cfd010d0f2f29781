"""Offline replay (nposts replay) and the lab-twin helpers, without DDS."""
import json
import os
from pathlib import Path

import numpy as np
import pytest

from nposts_sim.io.bags import ARM_NAMES, POST_NAMES, TOPICS, RigBagWriter, write_recording
from nposts_sim.replay_cli import dominant_frequency, infer_analysis, replay, run_from_name
from nposts_sim.rig.lab_twin import LaggedMotion, quantise_deg
from nposts_sim.rig.excitations import run_by_name

REPO = Path(__file__).resolve().parents[2]
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".cache" / "numba"))


def _cli(*args):
    from nposts_sim.cli import main
    return main(["replay", *args])


@pytest.fixture(scope="module")
def session():
    from nposts_sim.rig.session import RigSession
    return RigSession("rig_default")


@pytest.fixture(scope="module")
def short_bag(tmp_path_factory, session):
    """1.5 s synthetic 'lab' bag: 2 Hz, 20 mm shake; measured = the model itself, shifted by
    0.2 deg on L1 so the metrics are known."""
    d = tmp_path_factory.mktemp("short")
    t = np.arange(int(1.5 * 205) + 1) / 205.0
    z = 0.02 * np.sin(2 * np.pi * 2.0 * t) * np.minimum(t / 0.25, 1.0)
    cmd = np.repeat(z[:, None], 12, axis=1)
    path = d / "synthetic_lab"
    with RigBagWriter(path, "mcap") as w:
        for i, ti in enumerate(t):
            w.write_float_array(TOPICS["post_cmd"], ti, cmd[i])
            w.write_joint_state(TOPICS["lab_arms"], ti, ARM_NAMES, np.full(12, np.radians(30.0)))
    # replay once to obtain the model's own answer, then write it back as the "measurement"
    r = replay(path, session=session, analysis=dict(kind="harmonic", frequency_hz=2.0,
                                                    t_start=0.0, duration_s=1.5, ramp_s=0.0))
    meas = r["simulated"].copy()
    meas[:, 0] += np.radians(0.2)
    path2 = d / "synthetic_lab2"
    with RigBagWriter(path2, "mcap") as w:
        for i, ti in enumerate(r["t"]):
            w.write_float_array(TOPICS["post_cmd"], ti, cmd[i])
            w.write_joint_state(TOPICS["posts"], ti, POST_NAMES, cmd[i])
            w.write_joint_state(TOPICS["lab_arms"], ti, ARM_NAMES, meas[i])
    return path2


def test_replay_recovers_a_known_offset(short_bag, session):
    r = replay(short_bag, session=session, analysis=dict(kind="harmonic", frequency_hz=2.0,
                                                         t_start=0.0, duration_s=1.5, ramp_s=0.0))
    arms = r["report"]["arms"]
    assert arms["L1"]["rms_error_deg"] == pytest.approx(0.2, abs=1e-6)
    for lab in ARM_NAMES[1:]:
        assert arms[lab[9:]]["rms_error_deg"] < 1e-6
    assert r["rtf"] > 0.1


def test_replay_inferred_frequency_and_measured_drive(short_bag, session):
    r = replay(short_bag, session=session, drive="measured")
    assert r["report"]["analysis"]["kind"] == "harmonic"
    assert r["report"]["analysis"]["frequency_hz"] == pytest.approx(2.0, rel=0.05)
    assert "dominant" in r["report"]["analysis"]["source"]
    # posts == commands in this bag: same answer as the commands drive
    assert r["report"]["arms"]["L1"]["rms_error_deg"] == pytest.approx(0.2, abs=1e-6)


def test_cli_writes_report(short_bag, tmp_path, capsys):
    out = tmp_path / "rep"
    assert _cli(str(short_bag), "--out", str(out)) == 0
    rep = json.loads((out / "report.json").read_text())
    assert set(rep["arms"]) == {x[9:] for x in ARM_NAMES}
    assert {"overall", "left_right_asymmetry_pct"} <= set(rep)
    assert (out / "report.md").exists() and (out / "arms.png").exists()
    assert (out / "comparison_bag" / "metadata.yaml").exists()
    assert "rms_error_deg" in capsys.readouterr().out


def test_cli_bad_inputs(tmp_path, capsys):
    assert _cli(str(tmp_path / "nope"), "--out", str(tmp_path / "o")) == 2
    assert "bag not found" in capsys.readouterr().err
    # a simulated bag: no measured topic
    t = np.arange(10) / 205.0
    z = np.zeros((10, 12))
    write_recording(tmp_path / "simbag", t, z, None, None, z, None, None, z)
    assert _cli(str(tmp_path / "simbag"), "--out", str(tmp_path / "o")) == 2
    assert "no measured road-arm angles" in capsys.readouterr().err
    # wrong type on a known topic
    with RigBagWriter(tmp_path / "wrong", "mcap") as w:
        for i in range(5):
            w.write_float_array(TOPICS["lab_arms"], i / 205.0, np.zeros(12))
    assert _cli(str(tmp_path / "wrong"), "--out", str(tmp_path / "o")) == 2
    assert "expected sensor_msgs/msg/JointState" in capsys.readouterr().err
    # measured angles but no post motion
    with RigBagWriter(tmp_path / "nomotion", "mcap") as w:
        for i in range(5):
            w.write_joint_state(TOPICS["lab_arms"], i / 205.0, ARM_NAMES, np.zeros(12))
    assert _cli(str(tmp_path / "nomotion"), "--out", str(tmp_path / "o")) == 2
    assert "no post motion" in capsys.readouterr().err
    # bad --run
    assert _cli(str(tmp_path / "nomotion"), "--run", "shake_7mm", "--out", str(tmp_path / "o")) == 2


def test_inference_from_names_and_spectrum():
    assert run_from_name("shake_70mm_1.0hz_sqlite3").name == "shake_70mm_1.0hz"
    assert run_from_name("ramp_shake_90mm").name == "ramp_shake_90mm"
    assert run_from_name("whatever") is None
    t = np.arange(0, 15, 1 / 205.0)
    a = infer_analysis("shake_70mm_1.5hz", t, np.zeros((t.size, 12)))
    assert (a["kind"], a["frequency_hz"], a["ramp_s"]) == ("harmonic", 1.5, 3.0)
    a = infer_analysis("shake_70mm_1.5hz_cut", t[:615], np.zeros((615, 12)))
    assert a["ramp_s"] == 0.0 and a["duration_s"] == pytest.approx(t[614])
    z = np.sin(2 * np.pi * 1.3 * t)[:, None] * np.ones(12)
    f, frac = dominant_frequency(t, z)
    assert f == pytest.approx(1.3, abs=0.01) and frac > 0.9
    assert infer_analysis("x", t, z)["kind"] == "harmonic"


def test_lagged_motion_and_quantiser():
    spec = run_by_name("shake_70mm_1.0hz")
    m = LaggedMotion(spec)
    t = np.arange(5 * 205, 6 * 205) / 205.0
    y, yd, _ = m(t)
    # a first-order lag of tau at 1 Hz lags by atan(2 pi f tau) -> 2.88 deg
    c = np.sum(y[:, 0] * np.exp(-2j * np.pi * t))
    assert -np.degrees(np.angle(c)) - 90.0 == pytest.approx(np.degrees(np.arctan(2 * np.pi * 0.008)), abs=0.05)
    q = quantise_deg(np.array([30.0001, -70.0]))
    assert abs(q[0] - 30.0001) <= 120 / 2 ** 17 + 1e-12 and q[1] == -60.0


@pytest.mark.skipif(not (REPO / "bags" / "shake_70mm_1.0hz").exists(), reason="no shipped bags")
def test_shipped_bags_valid():
    from nposts_sim.io.bags import read_rig_bag, validate_bag
    for name in ("shake_70mm_1.0hz", "shake_70mm_1.0hz_sqlite3"):
        counts = validate_bag(REPO / "bags" / name)
        assert counts == {TOPICS["post_cmd"]: 3076, TOPICS["posts"]: 3076, TOPICS["lab_arms"]: 3076}
    a = read_rig_bag(REPO / "bags" / "shake_70mm_1.0hz")
    b = read_rig_bag(REPO / "bags" / "shake_70mm_1.0hz_sqlite3")
    assert np.array_equal(a.lab_arms.position, b.lab_arms.position)
