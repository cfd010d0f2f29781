"""`nposts iterate` on the rig (bolted scene: about 35x real time) and its input errors."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
BAG = REPO / "bags" / "shake_70mm_1.0hz"


def nposts(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "nposts_sim.cli", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("args, words", [
    (("--target", "no/such/bag"), "no such file"),
    (("--target", BAG, "--channels", "road_arm_X9"), "unknown channel"),
    (("--target", BAG, "--t0", "10", "--t1", "40"), "outside the target record"),
    (("--target", BAG, "--t0", "5", "--t1", "4"), "must be after"),
    (("--target", BAG, "--alpha", "0"), "--alpha"),
    (("--target", BAG, "--alpha", "nan"), "--alpha"),
    (("--target", BAG, "--tol", "1.5"), "--tol"),
    (("--target", BAG, "--frf-update", "broyden"), "--frf-update"),
    (("--target", BAG, "--frf-update", "secant", "--secant-min-frac", "0"), "--secant-min-frac"),
])
def test_bad_input_is_one_line_exit_2_no_traceback(tmp_path, args, words):
    p = nposts("iterate", *args, "--out", tmp_path / "o")
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert words in lines[0], lines[0]


def test_road_arm_targets_converge_on_the_bolted_rig(tmp_path):
    # Target: 4 s of the measured road-arm angles of the 1 Hz shake bag (lab twin: contact
    # scene, harness, other torsion bars), reached on rig_bolted by iterating the 12 post
    # drives (tolerance 5 %, at most 4 iterations).
    out = tmp_path / "twr"
    p = nposts("iterate", "--target", BAG, "--scene", "rig_bolted", "--t0", "4", "--t1", "8",
               "--max-iter", "4", "--out", out)
    assert p.returncode == 0, p.stdout + p.stderr
    d = json.loads((out / "iterations.json").read_text())
    assert d["status"] == "converged" and d["meta"]["scene"] == "rig_bolted"
    its = d["iterations"]
    assert its[-1]["max_rel_rms_error"] < 0.05 <= its[0]["max_rel_rms_error"]
    assert set(d["channels"]) == {f"road_arm_{s}{i}" for s in "LR" for i in range(1, 7)}
    assert min(d["identification"]["coherence_in_band"]["mean"].values()) > 0.9
    for f in ("iterations.md", "drive.csv", "achieved.csv", "target_vs_achieved.png",
              "error_vs_iteration.png"):
        assert (out / f).stat().st_size > 0
    drive = np.loadtxt(out / "drive.csv", delimiter=",", skiprows=1)
    assert drive.shape[1] == 13 and np.abs(drive[:, 1:]).max() < 0.150
    assert np.abs(drive[0, 1:]).max() < 1e-4 and np.abs(drive[-1, 1:]).max() < 1e-4  # at rest


def test_post_targets_on_ideal_posts_converge_in_one_iteration(tmp_path):
    # Ideal prescribed posts: sample().post_z is the setpoint, H = identity, u_1 = G r
    # reaches the measured post motion up to the Tikhonov shrink (about beta^2 = 0.25 %).
    out = tmp_path / "posts"
    p = nposts("iterate", "--target", BAG, "--scene", "rig_bolted", "--channels", "posts",
               "--t0", "4", "--t1", "8", "--out", out)
    assert p.returncode == 0, p.stdout + p.stderr
    d = json.loads((out / "iterations.json").read_text())
    assert d["status"] == "converged" and len(d["iterations"]) == 1
    assert d["iterations"][0]["max_rel_rms_error"] < 0.01
    assert min(d["identification"]["coherence_in_band"]["min"].values()) > 0.999


def test_post_targets_through_servo_hydraulic_posts_converge_by_iterating(tmp_path):
    # Servo-hydraulic posts (rig_bolted_hydraulic): the posts lag their setpoints (loop
    # bandwidth 21-52 Hz, docs/hydraulics.md) and sag under the load, so H is not the identity
    # and the first inverse-FRF drive leaves an error the iteration then removes. Target: the
    # measured post motion of the 1.5 Hz bag (the largest frequency shipped: the largest lag),
    # tolerance 0.5 % of its RMS, at most 5 iterations. Measured on rig_hydraulic: 2.6, 0.89,
    # 0.43, 0.23 % (docs/drive-iteration.md): each iteration about halves the error (alpha 0.7
    # on a well-identified plant), so the first iteration must be above 0.5 % and the error
    # must fall monotonically to below it.
    out = tmp_path / "posts_hyd"
    p = nposts("iterate", "--target", REPO / "bags" / "shake_70mm_1.5hz", "--scene",
               "rig_bolted_hydraulic", "--channels", "posts", "--t0", "4", "--t1", "8",
               "--tol", "0.005", "--max-iter", "5", "--out", out)
    assert p.returncode == 0, p.stdout + p.stderr
    d = json.loads((out / "iterations.json").read_text())
    assert d["status"] == "converged" and d["meta"]["scene"] == "rig_bolted_hydraulic"
    errs = [it["max_rel_rms_error"] for it in d["iterations"]]
    assert errs[0] > 0.005 > errs[-1] and len(errs) >= 2
    assert all(b < a for a, b in zip(errs, errs[1:]))
