"""Excitations of the test matrix (Table 1), the rig config and CSV-defined motions."""
import math
import re

import numpy as np
import pytest

from nposts_sim.errors import InputError
from nposts_sim.paths import config_dir
from nposts_sim.rig.excitations import (CsvMotion, csv_run, matrix_runs, pitch_gains, post_motion,
                                        run_by_name, sample_times)
from nposts_sim.rig.layout import rig_layout

# the reference rig's post order (data sheet "Frames"), spelled here to check config/rig.yaml
POST_NAMES = ("L1", "L2", "L3", "L4", "L5", "L6", "R1", "R2", "R3", "R4", "R5", "R6")

EPS = np.finfo(float).eps
RATE = 205.0
RUNS = matrix_runs()
HARMONIC = [r for r in RUNS if r.is_harmonic]
RAMPS = [r for r in RUNS if r.is_ramp]
PITCHY = [r for r in RUNS if r.kind in ("pitch", "ramp_pitch")]


# ----------------------------------------------------------------------------- config
def test_config_dir_is_repo_config_in_checkout():
    assert (config_dir() / "rig.yaml").is_file() and (config_dir() / "matrix.yaml").is_file()


def test_rig_yaml_values_match_data_sheet():
    c = rig_layout()
    assert c.post_order == POST_NAMES
    assert c.sample_rate_hz == 205.0
    assert c.envelope.uniform and tuple(c.envelope.post(0)) == (0.150, 1.0, 30.0)   # every post
    assert c.n_posts == 12 and c.stations_per_side == 6
    assert c.names("post_")[0] == "post_L1" and c.arm_joints[-1] == "road_arm_R6"
    assert c.rest_angle_rad == pytest.approx(math.radians(30.0), abs=1e-15)  # rounding of the literal
    # pan centre under the static contact point: pivot x - 0.405 cos(30 deg), computed from
    # the geometry (not stored); plate top -0.45 - 0.405 sin(30 deg) - 0.35 = -1.0025 m
    assert np.allclose(c.pan_x, c.pivot_x - 0.405 * math.cos(math.radians(30.0)), atol=1e-15, rtol=0)
    assert c.pan_z == pytest.approx(-1.0025, abs=1e-15)
    assert np.allclose(c.pivot_x[:6], [2.30, 1.52, 0.74, -0.04, -0.82, -1.60])
    assert np.all(c.pan_y[:6] == 1.36) and np.all(c.pan_y[6:] == -1.36)
    assert c.pan_kind[:6] == ("stops", "flat", "stops", "stops", "flat", "stops") == c.pan_kind[6:]


def test_rig_yaml_every_value_has_a_source_comment():
    text = (config_dir() / "rig.yaml").read_text()
    assert text.count("# source:") >= 13     # the pans' positions are derived, not stored


def test_bad_rig_yaml_names_file_and_key(tmp_path):
    p = tmp_path / "rig.yaml"
    p.write_text((config_dir() / "rig.yaml").read_text().replace("accel_mps2: 30.0", "accel_mps2: -3"))
    with pytest.raises(InputError, match=r"rig.yaml: envelope.accel_mps2: must be positive"):
        rig_layout(p)


# ----------------------------------------------------------------------------- matrix
def test_matrix_has_38_runs_with_unique_stable_names():
    names = [r.name for r in RUNS]
    assert len(RUNS) == 38 and len(set(names)) == 38
    for n in ("shake_70mm_1.0hz", "pitch_40mm_0.8hz", "ramp_shake_90mm", "ramp_pitch_90mm",
              "shake_70mm_1.5hz", "pitch_60mm_1.2hz", "shake_40mm_0.6hz"):
        assert n in names
    for r in HARMONIC:
        assert re.fullmatch(r"(shake|pitch)_\d+mm_\d\.\dhz", r.name)
        assert r.name == f"{r.kind}_{round(r.amplitude_m * 1000)}mm_{r.freq_hz:.1f}hz"
    kinds = [r.kind for r in RUNS]
    assert kinds.count("pitch") == 16 and kinds.count("shake") == 20
    assert kinds.count("ramp_pitch") == 1 and kinds.count("ramp_shake") == 1
    assert all(r.duration_s == 15.0 and r.env_ramp_s == 3.0 for r in HARMONIC)
    for r in RAMPS:
        assert (r.amplitude_m, r.rise_s, r.dwell_s, r.lead_s, r.tail_s) == (0.090, 0.2, 5.0, 0.5, 3.0)
        assert r.duration_s == pytest.approx(8.9, abs=1e-12)  # sum of five decimal literals


def test_run_by_name_and_close_names():
    assert run_by_name("shake_70mm_1.0hz").freq_hz == 1.0
    with pytest.raises(InputError, match=r"unknown run 'shake_75mm_1.0hz'.*close names: shake_70mm_1.0hz"):
        run_by_name("shake_75mm_1.0hz")


def test_matrix_count_mismatch_is_reported(tmp_path):
    p = tmp_path / "matrix.yaml"
    p.write_text((config_dir() / "matrix.yaml").read_text().replace("expected_runs: 38", "expected_runs: 37"))
    with pytest.raises(InputError, match="expected_runs is 37 but groups expand to 38"):
        matrix_runs(p)


# ----------------------------------------------------------------------------- harmonic
def _env_ref(t, T=15.0, r=3.0):
    out = np.empty_like(t)
    for k, tk in enumerate(t):
        out[k] = 0.0 if (tk < 0 or tk > T) else (tk / r if tk < r else ((T - tk) / r if tk > T - r else 1.0))
    return out


@pytest.mark.parametrize("spec", HARMONIC, ids=lambda r: r.name)
def test_harmonic_envelope_and_amplitude_exact_at_samples(spec):
    t = sample_times(spec, RATE)
    assert t[0] == 0.0 and t[-1] == pytest.approx(15.0, abs=1e-12) and len(t) == 15 * 205 + 1
    z, _, _ = post_motion(spec, t)
    front = z[:, 0]
    ref = _env_ref(t) * spec.amplitude_m * np.sin(2 * np.pi * spec.freq_hz * t)
    # same formula evaluated independently: only last-bit rounding of |z| <= 0.07 m differs
    assert np.max(np.abs(front - ref)) <= 4 * EPS * spec.amplitude_m
    assert front[0] == 0.0 and front[-1] == 0.0
    # plateau peaks t = (n + 1/4)/f in [3, 12]: z = A (sin at a rounded argument -> rel 1e-12)
    n = np.arange(math.ceil(3 * spec.freq_hz), math.floor(12 * spec.freq_hz - 0.25))
    tp = (n + 0.25) / spec.freq_hz
    zp, _, _ = post_motion(spec, tp)
    assert np.allclose(zp[:, 0], spec.amplitude_m, rtol=1e-12, atol=0)
    assert np.max(np.abs(z)) <= spec.amplitude_m * (1 + 4 * EPS)
    if spec.kind == "shake":
        assert np.all(z == z[:, :1])                      # every post in phase, bit-identical


@pytest.mark.parametrize("spec", PITCHY, ids=lambda r: r.name)
def test_pitch_pattern_collinear(spec):
    c = rig_layout()
    rng = np.random.default_rng(1)
    t = np.concatenate([sample_times(spec, RATE), rng.uniform(0, spec.duration_s, 500)])
    for arr in post_motion(spec, t, c.pan_x):
        for s in (0, 6):
            x = c.pan_x[s:s + 6]
            zf, zr = arr[:, s:s + 1], arr[:, s + 5:s + 6]
            line = zr + (zf - zr) * (x - x[5]) / (x[0] - x[5])
            # line through front and rear pan centres; 1e-12 (m, m/s, m/s^2) as specified
            assert np.max(np.abs(arr[:, s:s + 6] - line)) <= 1e-12
        assert np.array_equal(arr[:, :6], arr[:, 6:])     # left and right pans share x
    z, _, _ = post_motion(spec, t, c.pan_x)
    assert np.allclose(z[:, 5], -z[:, 0], atol=1e-15)     # rear 180 deg out of phase (gain -1 + rounding)
    g = pitch_gains(c.pan_x)
    assert g[0] == 1.0 and g[5] == pytest.approx(-1.0, abs=1e-15)


def test_ramp_pitch_front_up():
    spec = run_by_name("ramp_pitch_90mm")
    z, _, _ = post_motion(spec, np.array([3.0]))
    assert z[0, 0] == pytest.approx(0.090, abs=1e-15) and z[0, 5] == pytest.approx(-0.090, abs=1e-15)


# ----------------------------------------------------------------------------- ramp C2
@pytest.mark.parametrize("spec", RAMPS, ids=lambda r: r.name)
def test_ramp_is_c2_and_inside_envelope(spec):
    A, r = spec.amplitude_m, spec.rise_s
    t_up, t_dn = spec.lead_s, spec.lead_s + r + spec.dwell_s
    ends = np.array([0.0, t_up, t_up + r, t_dn, t_dn + r, spec.duration_s])
    z, zd, zdd = post_motion(spec, ends)
    # zero at the ends of rise/fall; (t - lead)/rise rounds to s = 1 - O(eps), where
    # S'' = 60 s (1-s)(1-2s) ~ 60 eps -> |zdd| ~ A 60 eps / r^2 ~ 3e-14; |zd| ~ A 30 eps^2 / r
    assert np.max(np.abs(zd)) <= 1e-20 and np.max(np.abs(zdd)) <= 100 * EPS * A / r ** 2
    assert np.allclose(z[:, 0], [0, 0, A, A, 0, 0], atol=1e-15)
    h = 1e-5
    t = np.arange(0.0, spec.duration_s + h / 2, h)
    z, zd, zdd = post_motion(spec, t)
    jerk = 60.0 * A / r ** 3                                  # max |S'''| = 60 -> max |z'''|
    # continuity: between neighbours (h apart) zd and zdd change by at most max|z''| h, max|z'''| h
    acc_max = 10.0 / math.sqrt(3.0) * A / r ** 2              # max |S''| = 10/sqrt(3)
    assert np.max(np.abs(np.diff(zd[:, 0]))) <= acc_max * h * (1 + 1e-9)
    assert np.max(np.abs(np.diff(zdd[:, 0]))) <= jerk * h * (1 + 1e-9)
    # peak acceleration finite and equal to the analytic value: the grid (h = 1e-5 s) misses the
    # peak instant by <= h/2, relative error ~ (h/r)^2 * O(10) ~ 1e-8 << 1e-6
    assert np.max(np.abs(zdd)) == pytest.approx(acc_max, rel=1e-6)
    assert np.max(np.abs(zdd)) < 30.0 and np.max(np.abs(zd)) < 1.0 and np.max(np.abs(z)) <= 0.150
    assert np.max(np.abs(zd[:, 0])) == pytest.approx(1.875 * A / r, rel=1e-6)


# ----------------------------------------------------------------------------- FD check
def _fd_check(spec, t, h, m3, m4, kinks):
    """Central differences of z (and zd) against zd (and zdd).

    Truncation error of a central difference is <= h^2/6 max|f'''|; rounding adds
    <= 2 delta / (2h) with delta the absolute evaluation error of f (sin at arguments up to
    2 pi f T ~ 140 rad: ~ (|w t| + 4) eps |A|, and the same times w for zd).
    """
    t = t[np.min(np.abs(t[:, None] - kinks[None, :]), axis=1) > 2 * h]   # stay off the kinks
    zp, zdp, _ = post_motion(spec, t + h)
    zm, zdm, _ = post_motion(spec, t - h)
    _, zd, zdd = post_motion(spec, t)
    w = 2 * math.pi * max(spec.freq_hz, 1.0 / spec.rise_s if spec.rise_s else 0.0)
    delta = (w * spec.duration_s + 4) * EPS * spec.amplitude_m
    tol_v = h * h / 6 * m3 + delta / h
    tol_a = h * h / 6 * m4 + w * delta / h
    assert np.max(np.abs((zp - zm) / (2 * h) - zd)) <= tol_v
    assert np.max(np.abs((zdp - zdm) / (2 * h) - zdd)) <= tol_a


@pytest.mark.parametrize("spec", HARMONIC[::3] + [HARMONIC[-1]], ids=lambda r: r.name)
def test_harmonic_derivatives_match_finite_differences(spec):
    A, w, r = spec.amplitude_m, 2 * math.pi * spec.freq_hz, spec.env_ramp_s
    m3 = A * (3 * w * w / r + w ** 3)           # |(e s)'''| <= A (3|e'| w^2 + w^3), e'' = 0 off kinks
    m4 = A * (4 * w ** 3 / r + w ** 4)
    t = np.random.default_rng(2).uniform(-0.5, 15.5, 2000)
    _fd_check(spec, t, 1e-4, m3, m4, np.array([0.0, r, 15.0 - r, 15.0]))


@pytest.mark.parametrize("spec", RAMPS, ids=lambda r: r.name)
def test_ramp_derivatives_match_finite_differences(spec):
    A, r = spec.amplitude_m, spec.rise_s
    t_up, t_dn = spec.lead_s, spec.lead_s + r + spec.dwell_s
    kinks = np.array([t_up, t_up + r, t_dn, t_dn + r])
    t = np.concatenate([np.random.default_rng(3).uniform(t_up, t_up + r, 500),
                        np.random.default_rng(4).uniform(t_dn, t_dn + r, 500),
                        np.linspace(0, spec.duration_s, 200)])
    _fd_check(spec, t, 1e-5, 60 * A / r ** 3, 360 * A / r ** 4, kinks)


def test_post_motion_zero_outside_run():
    spec = run_by_name("shake_70mm_1.0hz")
    for a in post_motion(spec, np.array([-1.0, 15.5, 20.0])):
        assert a.shape == (3, 12) and np.all(a == 0.0)


# ----------------------------------------------------------------------------- CSV motion
def _write(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    return path


def _cubic(t):
    j = np.arange(12)
    return 0.01 * (1 + j) * t[:, None] ** 3 - 0.02 * t[:, None] ** 2 + 0.003 * j * t[:, None] + 0.001


def test_csv_motion_reproduces_cubic_exactly_in_m_and_mm(tmp_path):
    tk = np.linspace(0.0, 2.0, 41)
    zk = _cubic(tk)
    p_m = _write(tmp_path / "m.csv", ["t"] + list(POST_NAMES), np.column_stack([tk, zk]))
    p_mm = _write(tmp_path / "mm.csv", ["t_s"] + [p + "_mm" for p in POST_NAMES], np.column_stack([tk, zk * 1e3]))
    t = np.linspace(0.0, 2.0, 333)
    j = np.arange(12)
    ref = (_cubic(t), 0.03 * (1 + j) * t[:, None] ** 2 - 0.04 * t[:, None] + 0.003 * j,
           0.06 * (1 + j) * t[:, None] - 0.04)
    for p in (p_m, p_mm):
        m = CsvMotion(p)
        for got, want in zip(m(t), ref):
            # a not-a-knot cubic spline reproduces a cubic exactly; only rounding remains
            assert np.max(np.abs(got - want)) <= 1e-12
    bare_mm = _write(tmp_path / "bare.csv", ["t"] + list(POST_NAMES), np.column_stack([tk, zk * 1e3]))
    assert np.allclose(CsvMotion(bare_mm, units="mm")(t)[0], ref[0], atol=1e-12)


def test_csv_motion_derivatives_consistent_and_held_outside(tmp_path):
    tk = np.linspace(0.0, 1.0, 21)
    zk = 0.05 * np.sin(2 * np.pi * tk)[:, None] * np.ones(12)
    p = _write(tmp_path / "s.csv", ["t"] + list(POST_NAMES), np.column_stack([tk, zk]))
    for method in ("cubic", "linear"):
        m = CsvMotion(p, method=method)
        t = np.random.default_rng(5).uniform(0.01, 0.99, 300)
        t = t[np.min(np.abs(t[:, None] - tk[None, :]), axis=1) > 1e-4]   # off the knots (linear kinks)
        h = 1e-6
        zp, zdp, _ = m(t + h)
        zm, zdm, _ = m(t - h)
        _, zd, zdd = m(t)
        # cubic pieces: FD error h^2/6 |z'''| (|z'''| < 0.05 (2 pi)^3 * 4 ~ 50) + rounding 1e-16/h
        assert np.max(np.abs((zp - zm) / (2 * h) - zd)) <= 1e-8
        assert np.max(np.abs((zdp - zdm) / (2 * h) - zdd)) <= 1e-7
        z, zd, zdd = m(np.array([-1.0, 2.0]))
        assert np.allclose(z, zk[[0, -1]], atol=1e-15) and np.all(zd == 0) and np.all(zdd == 0)


def test_csv_run_spec_drives_post_motion(tmp_path):
    tk = np.linspace(0.0, 1.0, 11)
    zk = np.outer(tk, np.ones(12)) * 0.01
    p = _write(tmp_path / "lin.csv", ["t"] + list(POST_NAMES), np.column_stack([tk, zk]))
    spec = csv_run(p)
    assert spec.kind == "csv" and spec.duration_s == 1.0 and spec.name == "lin"
    z, zd, _ = post_motion(spec, np.array([0.55]))
    assert np.allclose(z, 0.0055, atol=1e-15) and np.allclose(zd, 0.01, atol=1e-12)


@pytest.mark.parametrize("mutate, pattern", [
    (lambda h, r: (h[:3] + h[4:], [x[:3] + x[4:] for x in r]), r"missing column 'L3'"),
    (lambda h, r: (h, r[:2] + [r[2][:2] + ["nan"] + r[2][3:]] + r[3:]), r"line 4, column 'L2'.*not finite"),
    (lambda h, r: (h, r[:3] + [["0.1"] + r[3][1:]] + r[4:]), r"line 5, column 't'.*strictly increasing"),
    (lambda h, r: (h, r[:1] + [r[1][:5] + ["abc"] + r[1][6:]] + r[2:]), r"line 3, column 'L5'.*not a number"),
    (lambda h, r: (h[:1] + ["L1_mm"] + h[2:], r), r"mix units"),
    (lambda h, r: (h + ["extra"], [x + ["0"] for x in r]), r"unexpected column"),
    (lambda h, r: (h, r[:2] + [r[2][:-1]] + r[3:]), r"line 4: expected 13 values"),
])
def test_bad_csv_motion_names_row_and_column(tmp_path, mutate, pattern):
    header = ["t"] + list(POST_NAMES)
    rows = [[repr(0.1 * k)] + ["0.0"] * 12 for k in range(6)]
    h, r = mutate(header, rows)
    p = tmp_path / "bad.csv"
    p.write_text(",".join(h) + "\n" + "".join(",".join(x) + "\n" for x in r))
    with pytest.raises(InputError, match=pattern) as ei:
        CsvMotion(p)
    assert "bad.csv" in str(ei.value)


def test_shipped_sample_drive_file_reads_and_fits_the_envelope():
    """config/drives/sample_heave_roll.csv (the README's and docs/drive-files.md's example):
    mm columns, starts and ends at rest at mid-stroke, peaks at 15 + 10 mm, in the envelope."""
    from nposts_sim.rig.envelope import load_envelope
    path = config_dir() / "drives" / "sample_heave_roll.csv"
    spec = csv_run(path)
    assert spec.duration_s == pytest.approx(8.0)
    ts = np.arange(int(8.0 * 205) + 1) / 205.0
    z, zd, zdd = post_motion(spec, ts)
    assert np.max(np.abs(z[0])) == 0.0 and np.max(np.abs(z[-1])) < 1e-12
    # 25 mm peak on the left posts, 5 mm on the right (heave 15 +- roll 10)
    assert np.max(z[:, 0]) == pytest.approx(0.025, rel=2e-3)
    assert np.max(z[:, 6]) == pytest.approx(0.005, rel=2e-3)
    load_envelope().check(z, zd, zdd, t=ts).raise_if_violated("sample drive")
