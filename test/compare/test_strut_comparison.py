"""A strut vehicle through the comparison: the metrics follow the layout's suspension
coordinate (SI in: rad for arms, m for struts; out in deg / mm, keys ``*_deg`` / ``*_mm``).

The synthetic strut bag is rig_car's own answer (test/replay/_bags.py write_model_answer: a
1 s, 2 Hz, 15 mm shake simulated and its strut travel written back, float64, as the
"measured" stream). Replayed on the same scene it reproduces the measurement but for the
spline's end condition of the one-sample-shorter bag (test_replay_layout.py: ~1e-8 deg on
the arms; here bounded by TOL_MM = 1e-6 mm, far below any model difference: the struts move
by millimetres, which the test checks). A measured stream shifted by 2 mm must come out as an
offset of -2 mm on every strut (sim - meas) and no dynamic error: metres read as radians would show
0.115 deg instead."""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from nposts_sim.compare.metrics import RunningStats, compute_report, metric_keys
from nposts_sim.errors import InputError
from nposts_sim.rig.files import layout_of_scene

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "replay"))
from _bags import write_bag, write_model_answer  # noqa: E402

SCENE = "rig_car"
TOL_MM = 1e-6


@pytest.fixture(scope="module")
def car():
    lay = layout_of_scene(SCENE)
    assert lay.is_strut.all()
    return lay


def _signals(lay, shift_m):
    t = np.arange(0, 4.0, 1.0 / lay.sample_rate_hz)
    meas = np.outer(0.01 * np.sin(2 * np.pi * 1.0 * t), 1.0 + 0.1 * np.arange(lay.n_posts))
    return t, meas, meas + shift_m


def test_strut_metrics_are_in_mm(car):
    t, meas, sim = _signals(car, 0.001)                # the model 1 mm above the measurement
    rep = compute_report(t, meas, sim, frequency_hz=1.0, ramp_s=0.0, layout=car)
    assert rep["analysis"]["unit"] == "mm" and set(rep["overall"]) == set(metric_keys("mm"))
    o = rep["overall"]
    # 1 mm offset, no dynamic error: rounding of 1e-3 + O(1e-2) values only (1e-12 mm)
    assert o["offset_mm"] == pytest.approx(1.0, abs=1e-9)
    assert o["rms_error_mm"] == pytest.approx(1.0, abs=1e-9)
    assert o["dynamic_rms_error_mm"] < 1e-5 and o["peak_error_mm"] == pytest.approx(1.0, abs=1e-9)
    assert o["phase_lag_deg"] == pytest.approx(0.0, abs=1e-9)
    amp = rep["analysis"]["mean_amplitude_mm"]["measured"]
    assert amp["L1"] == pytest.approx(10.0, rel=1e-3)           # 10 mm of travel (205 samples/s)
    # the online statistics agree
    rs = RunningStats(layout=car, frequency_hz=1.0, duration_s=4.0, ramp_s=0.0)
    for k in range(t.size):
        rs.update(t[k], meas[k], sim[k])
    snap = rs.snapshot()
    for key in metric_keys("mm"):
        # the dynamic error sqrt(rms^2 - offset^2) of a pure offset is cancellation noise,
        # sqrt(rounding of 1 mm^2) ~ 1e-7 mm, which the two summation orders do not share
        tol = 1e-6 if key == "dynamic_rms_error_mm" else 1e-9
        assert snap["overall"][key] == pytest.approx(o[key], rel=1e-9, abs=tol), key


def test_a_vehicle_mixing_struts_and_arms_is_refused():
    from nposts_sim.rig.layout import rig_layout
    mixed = rig_layout().with_suspension(["strut"] + ["trailing_arm"] * 5)
    q = np.zeros((10, 12))
    with pytest.raises(InputError, match=r"stations L1, R1 are struts \(travel, mm\)") as e:
        compute_report(np.arange(10) * 0.01, q, q, layout=mixed)
    assert "\n" not in str(e.value)


@pytest.fixture(scope="module")
def strut_bag(tmp_path_factory):
    d = tmp_path_factory.mktemp("car")
    path, lay = write_model_answer(d, SCENE)
    from nposts_sim.io.bags import read_rig_bag
    rec = read_rig_bag(path, layout=lay)
    assert rec.lab_arms.names == lay.arm_joints               # strut_L1 .. strut_R2, m
    shifted = write_bag(d / "shifted", lay, rec.lab_arms.t, rec.post_cmd.position,
                        rec.lab_arms.position + 0.002)
    return path, shifted, lay


def _cli(*args):
    from nposts_sim.cli import main
    return main(["replay", *args])


def test_replay_of_a_strut_bag_reports_mm(strut_bag, tmp_path, capsys):
    path, _, lay = strut_bag
    out = tmp_path / "rep"
    assert _cli(str(path), "--scene", SCENE, "--out", str(out)) == 0
    rep = json.loads((out / "report.json").read_text())
    assert list(rep["arms"]) == list(lay.post_order) and rep["analysis"]["unit"] == "mm"
    assert rep["overall"]["rms_error_mm"] < TOL_MM and rep["overall"]["peak_error_mm"] < TOL_MM
    amp = rep["analysis"]["mean_amplitude_mm"]["measured"]
    assert min(amp.values()) > 1.0                            # the struts moved (mm)
    md = (out / "report.md").read_text()
    assert md.startswith("# Strut travel comparison") and "RMS error (mm)" in md
    assert "rms_error_mm" in capsys.readouterr().out
    assert (out / "arms.png").exists()


def test_a_2mm_shift_of_the_measured_travel_is_a_2mm_offset(strut_bag):
    from nposts_sim.replay_cli import replay
    _, shifted, _ = strut_bag
    rep = replay(shifted, scene=SCENE)["report"]
    for m in rep["arms"].values():                     # signed, per strut: sim - meas
        assert m["offset_mm"] == pytest.approx(-2.0, abs=TOL_MM)
        assert m["dynamic_rms_error_mm"] < 1e-3        # sqrt(rms^2 - off^2) of 1e-6 mm errors
    assert rep["overall"]["offset_mm"] == pytest.approx(2.0, abs=TOL_MM)   # overall: the RMS
