"""Selective inertia scaling (bodies[].inertia_scaling, rig: {inertia_scaling: N}).

A road arm (data-sheet mass and inertia) on a penalty revolute to the ground and a road wheel
on a penalty revolute to the arm, both about y, the wheel 0.15 m outboard of the arm so that
its weight loads the pins with a moment about x (the perpendicular inertias take part in the
pin modes). Released from 30 deg below the horizontal, the wheel spinning at 10 rad/s: the
swing about y and the spin are the physical motion; scaling the inertias perpendicular to y
must leave them unchanged while the stable time-step estimate grows.
"""
import os
from pathlib import Path

os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[2] / ".cache/numba"))

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from nposts_sim.scene import SceneError, load_scene  # noqa: E402
from nposts_sim.scene.parse import scale_inertia_perpendicular  # noqa: E402
from nposts_sim.simulator import Simulator  # noqa: E402

L, TH0 = 0.405, np.radians(30.0)          # arm length m, release angle below the horizontal
M_ARM, I_ARM = 75.26, [0.37, 0.77, 0.77]  # config/vehicle.yaml road_arm (along, y, third)
M_WHEEL, I_WHEEL = 70.0, [2.0, 3.6, 2.0]  # road_wheel (x, spin axis y, z)
OUTBOARD = 0.15                           # m, wheel centre beside the arm's centre line (y)
SPIN = 10.0                               # rad/s, the wheel's initial spin about y


def arm_wheel(factor=None, dt=None):
    d = np.array([-np.cos(TH0), 0.0, -np.sin(TH0)])     # pivot -> axle
    R_arm = np.column_stack([d, [0.0, 1.0, 0.0], np.cross(d, [0.0, 1.0, 0.0])])
    axle = L * d + [0.0, OUTBOARD, 0.0]
    arm = {"name": "arm", "mass": M_ARM, "inertia": I_ARM, "position": (0.5 * L * d).tolist(),
           "rotation": R_arm.tolist()}
    wheel = {"name": "wheel", "mass": M_WHEEL, "inertia": I_WHEEL, "position": axle.tolist(),
             "angular_velocity": [0.0, SPIN, 0.0]}
    if factor is not None:
        for b in (arm, wheel):
            b["inertia_scaling"] = {"axis": [0.0, 1.0, 0.0], "factor": factor}
    scene = {"name": "arm_wheel", "bodies": [{"name": "ground", "fixed": True}, arm, wheel],
             "joints": [{"name": "pivot", "type": "revolute", "body1": "ground", "body2": "arm",
                         "point": [0.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0], "stiffness": 2e7},
                        {"name": "axle", "type": "revolute", "body1": "arm", "body2": "wheel",
                         "point": axle.tolist(), "axis": [0.0, 1.0, 0.0], "stiffness": 2e7}],
             "solver": {"output_rate": 1000.0, "energy_bound": 0.0}}
    if dt is not None:
        scene["solver"]["dt"] = dt
    return scene


def swing(res):
    """Arm angle below the horizontal (rad) from the axle's position, and the wheel spin."""
    p = res.body("wheel")
    return np.arctan2(-p[:, 2], -p[:, 0]), res.w[:, res.body_names.index("wheel"), 1]


def test_scaling_keeps_the_axis_moment_and_scales_the_perpendicular_block():
    I = np.array([[2.0, 0.1, 0.05], [0.1, 3.0, 0.2], [0.05, 0.2, 1.5]])
    a = np.array([0.0, 0.6, 0.8])
    S = scale_inertia_perpendicular(I, a, 16.0)
    u = np.array([1.0, 0.0, 0.0])
    v = np.cross(a, u)
    assert S @ a @ a == pytest.approx(I @ a @ a, rel=1e-12)          # moment about the axis
    assert S @ u @ a == pytest.approx(I @ u @ a, rel=1e-12)          # couplings kept
    for x, y in ((u, u), (v, v), (u, v)):
        assert S @ x @ y == pytest.approx(16.0 * (I @ x @ y), rel=1e-12)
    assert np.all(np.linalg.eigvalsh(S) > 0)
    spec = load_scene(arm_wheel(16.0))
    arm = spec["bodies"][1]
    # the arm's own y is the world y: its along-arm and third moments x16, 0.77 kept
    assert np.allclose(np.diag(arm["inertia"]), [16 * 0.37, 0.77, 16 * 0.77])
    assert np.allclose(arm["inertia_given"], np.diag(I_ARM))


def test_bad_scaling_is_refused():
    for factor, where in ((0.5, "factor"), (1e5, "factor")):
        with pytest.raises(SceneError, match=where):
            load_scene(arm_wheel(factor))
    s = arm_wheel()
    s["bodies"][0]["inertia_scaling"] = {"axis": [0, 1, 0], "factor": 4.0}
    with pytest.raises(SceneError, match="free rigid body"):
        load_scene(s)


def test_motion_about_the_joint_axis_is_unchanged_while_the_stable_dt_grows():
    base = Simulator(arm_wheel())
    scaled = Simulator(arm_wheel(16.0))
    b0, b1 = base.built, scaled.built
    print(b0.dt_limit, b0.dt_body, b0.dt_element, "|", b1.dt_limit, b1.dt_body, b1.dt_element)
    assert b0.dt_body == "arm" and b0.dt_element == "joint 'axle' (revolute penalty)"
    assert b1.dt_limit > 1.25 * b0.dt_limit
    ref = Simulator(arm_wheel(dt=b0.dt_limit / 8))          # unscaled, converged in dt
    th_ref, w_ref = swing(ref.run(2.0))
    th0, w0 = swing(base.run(2.0))
    th1, w1 = swing(scaled.run(2.0))
    amp = np.ptp(th_ref)
    e0 = np.max(np.abs(th0 - th_ref))
    e1 = np.max(np.abs(th1 - th_ref))
    print(f"swing p-p {np.degrees(amp):.2f} deg; largest error unscaled {np.degrees(e0):.2e} deg, "
          f"x16 {np.degrees(e1):.2e} deg; spin error {np.max(np.abs(w0 - w_ref)):.2e} / "
          f"{np.max(np.abs(w1 - w_ref)):.2e} rad/s")
    # tolerance: the static pin compliance angle, load / k / L = (145 kg 9.81 m/s^2) / 2e7 N/m
    # / 0.405 m = 1.8e-4 rad = 0.01 deg: the scaled pin modes ring at other frequencies after
    # the release, so the arm's angle may differ by up to that order. Measured: 8.2e-4 deg
    # (x16 at its own dt), 1.6e-4 deg (unscaled at its own dt) on a 120 deg swing.
    assert e1 < np.radians(0.01), np.degrees(e1)
    # the spin about the frictionless axle: no moment about y reaches the wheel (its pins lie
    # on its y axis, Ixx = Izz); exactly kept by either model
    assert np.max(np.abs(w1 - w_ref)) < 1e-9 * SPIN


def test_rig_option_scales_arms_and_wheels_and_names_the_next_limit():
    """On the default contact rig the estimate is set by the arm's axle pins; with x16 it
    grows 12 % and the arm's stiffest element becomes its torsion-bar element (the data
    sheet's 2e6 N m/rad stops on the arm's 0.77 kg m^2 moment about y, which scaling must not
    touch); the wheels' contact friction limit moves from 3.7e-4 s to 5.1e-4 s."""
    from nposts_sim.scene.build import build
    from nposts_sim.scene.contact import build_contact
    out = {}
    for f in (1.0, 16.0):
        spec = load_scene({"name": "rig", "rig": {"variant": "contact", "inertia_scaling": f}})
        b = build(spec, contact_builder=build_contact)
        per_body = {n: (dt, e) for n, dt, e in b.dt_table}
        out[f] = (b, per_body)
        arm = next(x for x in spec["bodies"] if x["name"] == "road_arm_L1")
        assert np.allclose(np.diag(arm["inertia"]), [0.37 * f, 0.77, 0.77 * f])
        hull = next(x for x in spec["bodies"] if x["name"] == "hull")
        assert hull["inertia_scaling"] is None
    (b1, t1), (b16, t16) = out[1.0], out[16.0]
    assert b1.dt_body.startswith("road_arm") and "axle" in b1.dt_element
    assert b16.dt_body.startswith("road_arm") and b16.dt_element.startswith("rotational spring")
    assert 1.10 < b16.dt_limit / b1.dt_limit < 1.15
    assert t1["wheel_L1"][1] == t16["wheel_L1"][1] == "contact 'wheel_L1' friction"
    assert t16["wheel_L1"][0] > 1.3 * t1["wheel_L1"][0]
