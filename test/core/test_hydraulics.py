"""Servo-hydraulic actuator (core.hydraulics) on its own: one post body carrying a rigid mass
(config/scenes/examples/hydraulic_post.yaml, no vehicle), against the linearisation of the
same model (rig.hydraulic_linear), the oil-column formula, and the solver's invariants.
"""
import hashlib

import numpy as np
import pytest
from scipy.linalg import expm

from nposts_sim.core import hydraulics as H
from nposts_sim.core import model as M
from nposts_sim.rig import hydraulic_linear as L
from nposts_sim.scene import SceneError, load_scene
from nposts_sim.scene.hydraulics import oil_column_hz
from nposts_sim.simulator import Simulator

SCENE = "config/scenes/examples/hydraulic_post.yaml"
G = 9.81


class Post:
    """The single-actuator scene at its static equilibrium, driven by a setpoint function."""

    def __init__(self, setpoint=None, level=H.LEVEL_DISPLACEMENT, overrides=None):
        spec = load_scene(SCENE)
        if overrides:
            raw = {"name": "hydraulic_post", "bodies": [{"name": "post", "mass": 500.0,
                                                          "inertia": [10.0, 10.0, 10.0]}],
                   "prescribed": [{"body": "post", "axis": [0, 0, 1],
                                   "motion": {"type": "external"}}],
                   "hydraulics": {"actuators": [{"body": "post"}], **overrides},
                   "solver": {"dt": 2.0e-4, "output_rate": 1000.0}}
            spec = load_scene(raw)
        self.fn = setpoint or (lambda t: (np.zeros_like(t), np.zeros_like(t)))
        self.sim = Simulator(spec, external_drive=self._drive)
        self.row = self.sim.hm.p[0].copy()
        sp = self.sim.hm.sp
        self.ps, self.pr = sp[H.SP_PS], sp[H.SP_PR]
        self.fl = -self.sim.model.mass[0] * G          # the axis load: the post's own weight
        self.y_eq = L.equilibrium(self.row, self.ps, self.pr, self.fl)
        self.sim.hs.y[0] = self.y_eq
        self.sim.hs.st[H.ST_LEVEL] = level
        self.sim.begin_energy()

    def kick(self, v):
        """Post velocity v (m/s) in the actuator and the body state alike; new energy datum."""
        self.sim.hs.y[0, H.Y_V] = v
        self.sim.state.v[0, 2] = v
        self.sim.state.pr_s[0, 1] = v
        self.sim.begin_energy()

    def _drive(self, t):
        d = np.zeros((len(t), 1, 3))
        d[:, 0, 0], d[:, 0, 1] = self.fn(t)
        return d

    def run(self, duration, rate=5000.0):
        return self.sim.run(duration, output_rate=rate)


def fit(t, y, f):
    """Complex amplitude of y at frequency f (least squares on sin, cos, offset)."""
    w = 2 * np.pi * f
    M = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(M, y, rcond=None)
    return c[0] - 1j * c[1]


def test_step_response_matches_the_linearised_model():
    step, t0 = 0.5e-3, 0.05        # small step: the valve stays far from saturation
    post = Post(lambda t: (np.where(t >= t0, step, 0.0), np.zeros_like(t)))
    res = post.run(0.25)
    A, Br, _, _ = L.linearise(post.row, post.ps, post.pr, post.fl)
    dt = 1.0 / 5000.0
    Phi = expm(A * dt)
    Gam = np.linalg.solve(A, (Phi - np.eye(H.NY)) @ Br)
    x = np.zeros(H.NY)
    lin = []
    for tk in res.t:
        lin.append(x[H.Y_S])
        x = Phi @ x + Gam * (step if tk >= t0 else 0.0)
    lin = np.array(lin)
    sim = res.pr[:, 0, 0]
    # tolerance 5 % of the step: the valve's flow gain differs between opening directions by
    # sqrt((ps - pa) / (pa - pr)) ~ 6 % at this load (the Jacobian averages the two), and the
    # RK4 substeps / trapezoid step add < 1e-3 of the step at these frequencies
    assert np.max(np.abs(sim - lin)) < 0.05 * step
    # the response is a real servo: overshoot, then settles at the setpoint (integral action)
    assert sim.max() > 1.05 * step and abs(sim[-1] - step) < 0.05 * step


# the other code paths: first-order valve, plain (not high-passed) delta-P, derivative action
VARIANT = {"actuator": {"valve_order": 1, "valve_frequency_Hz": 60.0},
           "servo": {"dp_highpass_s": 0.0, "kdp_per_Pa": 1.0e-8, "kd_s_per_m": 0.05}}


@pytest.mark.parametrize("freq, overrides", [(3.0, None), (15.0, None), (35.0, None),
                                             (60.0, None), (5.0, VARIANT), (30.0, VARIANT)])
def test_frequency_response_matches_the_linearised_transfer_function(freq, overrides):
    # small enough for the linear regime: the dynamic delta-P (m w^2 amp / A, x the resonant
    # peak) stays below ~1 MPa against the ~10 MPa drop across the open land
    amp = 0.3e-3 * min(1.0, (15.0 / freq) ** 2)
    w = 2 * np.pi * freq
    ramp = 0.1                 # s, smooth onset (no start transient beyond the loop's)

    def sp(t):
        e = np.clip(t / ramp, 0, 1)
        return amp * e * np.sin(w * t), amp * (e * w * np.cos(w * t) + (t < ramp) / ramp * np.sin(w * t))

    post = Post(sp, overrides=overrides)
    # a stable loop; states a variant does not use (the spool rate of a first-order valve,
    # the delta-P low-pass when it is plain) stay constant: exact zero eigenvalues
    p = L.poles(post.row, post.ps, post.pr, post.fl)
    assert np.all((p.real < 0) | (np.abs(p) == 0.0)), p
    n_per = max(3, int(round(0.3 * freq)))
    t_end = 0.7 + n_per / freq
    res = post.run(t_end)
    keep = res.t >= t_end - n_per / freq - 1e-9
    g_sim = fit(res.t[keep], res.pr[keep, 0, 0], freq) / (-1j * amp)   # input amp sin = Re(-j amp e^jwt)
    g_lin = L.frequency_response(post.row, post.ps, post.pr, post.fl, [freq])[0]
    # gain within 5 % (valve direction asymmetry, see the step test), phase within 3 deg
    assert abs(abs(g_sim) / abs(g_lin) - 1) < 0.05, (abs(g_sim), abs(g_lin))
    dphi = np.degrees(np.angle(g_sim / g_lin))
    assert abs(dphi) < 3.0, (np.degrees(np.angle(g_sim)), np.degrees(np.angle(g_lin)))


def test_loop_bandwidth_is_where_the_linear_model_puts_it():
    """Without feed-forward the -3 dB frequency of the simulated loop is the linear one's."""
    post = Post(overrides={"servo": {"kff_s_per_m": 0.0}})
    fb = L.bandwidth_hz(post.row, post.ps, post.pr, post.fl)
    assert 20.0 < fb < 80.0          # "several tens of Hz" (docs/hydraulics.md)
    f_oil, _ = oil_column_hz(post.row)
    assert fb < f_oil * 1.5          # oil column (unloaded) not far below the loop: by design
    amp, w = 0.3e-3, 2 * np.pi * fb
    post.fn = lambda t: (amp * np.clip(t / 0.1, 0, 1) * np.sin(w * t), 0.0 * t)
    n_per = 10
    t_end = 0.7 + n_per / fb
    res = post.run(t_end)
    keep = res.t >= t_end - n_per / fb - 1e-9
    g = abs(fit(res.t[keep], res.pr[keep, 0, 0], fb)) / amp
    assert abs(g - 10 ** (-3 / 20)) < 0.04     # -3 dB +- 0.5 dB (same reasons as above)


def test_oil_column_rings_at_the_formula_frequency():
    """Valve level, spool at null (loop open, chambers sealed): a small velocity kick rings
    at f = sqrt(beta A^2 (1/Va + 1/Vb) / m) / (2 pi), m = post body + piston."""
    post = Post(level=H.LEVEL_VALVE)
    post.sim.hs.y[0, H.Y_XV] = 0.0
    post.kick(1e-2)          # 10 mm/s kick: 36 um, 0.4 MPa pressure swing: linear
    res = post.run(0.3)
    # velocity, linear trend removed (the post creeps down through the seal leakage at
    # CL dp / A ~ 0.07 mm/s, which would shift displacement zero crossings)
    s = res.pr[:, 0, 1] - np.polyval(np.polyfit(res.t, res.pr[:, 0, 1], 1), res.t)
    up = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    tz = res.t[up] - s[up] * (res.t[up + 1] - res.t[up]) / (s[up + 1] - s[up])
    f_meas = (len(tz) - 1) / (tz[-1] - tz[0])
    f_oil, k = oil_column_hz(post.row)
    zeta = post.row[H.HP_CVIS] / (2 * np.sqrt(k * post.row[H.HP_MASS]))
    f_damped = f_oil * np.sqrt(1 - zeta ** 2)
    # 0.5 %: interpolated zero crossings at 5 kHz over > 10 periods resolve ~1e-4; the pressure
    # dependence of the flow at null is nil (spool closed); leakage adds ~1e-6 damping
    assert abs(f_meas / f_damped - 1) < 5e-3, (f_meas, f_damped)
    assert 40.0 < f_oil < 50.0               # the 530 kg post + piston of this scene


def test_pressures_stay_physical_and_energy_balances_under_saturation():
    """A 50 mm, 5 Hz setpoint asks for 1.6 m/s: the valve saturates, a chamber empties towards
    the return pressure; pressures stay in [0, relief] and the mechanical energy balance
    (actuator power = (m s'' - F.axis) s' of the hydraulic motion) stays closed."""
    amp, w = 0.05, 2 * np.pi * 5.0
    post = Post(lambda t: (amp * np.sin(w * t), amp * w * np.cos(w * t)))
    # record the chamber pressures sample by sample
    pa, pb, xv = [], [], []
    sim = post.sim
    n = int(round(1.0 / 5000.0 / sim.dt))
    for k in range(1500):
        tt = sim.t + sim.dt * np.arange(n + 1)
        sim.advance(n, sim.drive_rows(tt))
        pa.append(sim.hs.y[0, H.Y_PA])
        pb.append(sim.hs.y[0, H.Y_PB])
        xv.append(sim.hs.y[0, H.Y_XV])
    pa, pb, xv = map(np.array, (pa, pb, xv))
    relief = post.row[H.HP_PMAX]
    assert pa.min() >= 0.0 and pb.min() >= 0.0
    assert pa.max() <= relief and pb.max() <= relief
    assert np.max(np.abs(xv)) == pytest.approx(1.0)          # it did saturate
    assert min(pa.min(), pb.min()) < 0.5 * post.pr + 1e5      # a chamber near return / cavitating
    from nposts_sim.core.energy import energy_ratio
    # the post is the only moving body: its kinetic + gravity energy against the actuator work;
    # trapezoid of the sampled power, error O((w dt)^2) ~ 1e-5, and the work is ~1e3 J
    assert abs(energy_ratio(sim.state.E) - 1.0) < 1e-3
    assert sim.hs.st[H.ST_MODE] == H.RUNNING


# ---- hydraulics absent: nothing changes ---------------------------------------------------
DRIVEN = {
    "name": "driven_oscillator",
    "bodies": [
        {"name": "shaker", "mass": 10.0, "inertia": [1.0, 1.0, 1.0]},
        {"name": "mass", "mass": 2.0, "inertia": [0.01, 0.02, 0.03], "position": [0.0, 0.0, -0.5]},
    ],
    "joints": [{"name": "guide", "type": "prismatic", "body1": "shaker", "body2": "mass",
                "point": [0.0, 0.0, -0.5], "axis": [0, 0, 1], "stiffness": 1.0e6}],
    "elements": [{"name": "spring", "type": "truss", "body1": "shaker", "point1": [0, 0, 0],
                  "body2": "mass", "point2": [0, 0, -0.5], "stiffness": 2.0e4, "damping": 5.0}],
    "prescribed": [{"body": "shaker", "axis": [0, 0, 1],
                    "motion": {"type": "harmonic", "amplitude": 0.01, "frequency": 7.0}}],
    "solver": {"output_rate": 1000.0},
}
# sha1 of the recording of each scene, 0.5 s, computed with the code before the hydraulics
# effect existed (commit f30545b) on this machine's numpy / numba (fastmath off)
BEFORE = {"config/scenes/examples/chain.yaml": "f04ebfd004c3e25be34400e465aba4b433ec7a08",
          "config/scenes/examples/pendulum.yaml": "35cc66fded62b33c056faf7b32e5852d4449ad13",
          "driven": "e04341095b8a5e2732e3ce0a9672a8698d805aef"}


def _digest(res):
    h = hashlib.sha1()
    for a in (res.t, res.x, res.R, res.v, res.w, res.rs, res.pr, res.energy_ratio):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


@pytest.mark.parametrize("scene", sorted(BEFORE))
def test_without_hydraulics_results_are_bit_identical_and_the_kernel_never_runs(scene):
    sim = Simulator(DRIVEN if scene == "driven" else scene)
    assert not sim.hydraulic and sim.model.eff[M.EFF_HYDRAULICS] == 0
    res = sim.run(0.5)
    assert _digest(res) == BEFORE[scene]
    assert sim.hs.st[H.ST_SUBSTEPS] == 0 and sim.hs.y.shape == (0, H.NY)


def test_hydraulic_substeps_follow_the_stiff_rates():
    post = Post()
    info = post.sim.built.extra["hydraulics_info"]
    n = int(post.sim.hm.sp[H.SP_NSUB])
    assert n == info["substeps"] >= 1
    assert post.sim.dt / n <= info["substep_max_s"] * (1 + 1e-12)
    assert post.sim.hs.st[H.ST_SUBSTEPS] == 0
    post.run(0.01)
    # the counter counts committed substeps (the corrector restarts from the saved station)
    assert post.sim.hs.st[H.ST_SUBSTEPS] == n * round(0.01 / post.sim.dt)
    # the estimate covers the linearised actuator's fastest eigenvalue inside RK4's region
    lam = np.max(np.abs(L.poles(post.row, post.ps, post.pr, post.fl)))
    assert lam * info["substep_max_s"] < 2.6


# ---- scene validation ------------------------------------------------------------------------
def _scene(hyd, motion="external"):
    return {"name": "bad", "bodies": [{"name": "post", "mass": 100.0, "inertia": [1, 1, 1]},
                                      {"name": "box", "mass": 1.0, "inertia": [1, 1, 1]}],
            "prescribed": [{"body": "post", "motion": {"type": motion}}],
            "hydraulics": hyd, "solver": {"dt": 1e-4}}


@pytest.mark.parametrize("hyd, motion, key, words", [
    ({"actuators": [{"body": "post"}], "actuator": {"piston_area_m2": -1e-3}}, "external",
     "hydraulics.actuator.piston_area_m2", "positive"),
    ({"actuators": [{"body": "post", "servo": {"kp_per_m": "fast"}}]}, "external",
     "hydraulics.actuators[0].servo.kp_per_m", "number"),
    ({"actuators": [{"body": "box"}]}, "external", "hydraulics.actuators[0].body",
     "not a prescribed body"),
    ({"actuators": [{"body": "post"}]}, "fixed", "hydraulics.actuators[0].body", "external"),
    ({"actuators": [{"body": "post"}], "station": {"supply_presure_Pa": 1e7}}, "external",
     "hydraulics.station.supply_presure_Pa", "unknown key"),
    ({"actuators": [{"body": "post", "actuator": {"valve_order": 3}}]}, "external",
     "hydraulics.actuators[0].actuator.valve_order", "[1, 2]"),
    ({"actuators": [{"body": "post"}], "interlocks": {"displacement_limit_m": 0.2}}, "external",
     "hydraulics.interlocks.displacement_limit_m", "half stroke"),
    ({"actuators": [{"body": "post", "interlocks": {"displacement_limit_m": 0.2}}]}, "external",
     "hydraulics.actuators[0].interlocks.displacement_limit_m", "half stroke"),
    ({"actuators": []}, "external", "hydraulics.actuators", "at least one"),
    ({"actuators": [{"body": "post"}], "station": {"return_pressure_Pa": 3e7}}, "external",
     "hydraulics.station.return_pressure_Pa", "below the supply"),
])
def test_bad_hydraulic_values_name_the_key(hyd, motion, key, words):
    with pytest.raises(SceneError) as e:
        load_scene(_scene(hyd, motion))
    msg = str(e.value)
    assert key in msg and words in msg, msg
