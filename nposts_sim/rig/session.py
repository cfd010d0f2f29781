"""RigSession: the settled rig, advanced sample by sample (ROS-free driver of rig_node)."""
from typing import NamedTuple

import numpy as np

from nposts_sim.simulator import Simulator

from .envelope import load_envelope
from .settle import settle
from .vehicle import POSTS

DEFAULT_SCENE = "rig_default"


class RigSample(NamedTuple):
    t: float
    arm_angle: np.ndarray    # (12,) rad
    arm_rate: np.ndarray     # (12,) rad/s
    arm_torque: np.ndarray   # (12,) N m (torsion bar element: spring + damping + friction + stops)
    post_z: np.ndarray       # (12,) m from neutral
    post_v: np.ndarray       # (12,) m/s
    post_force: np.ndarray   # (12,) N load the post carries


def _quat(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


class RigSession:
    """sess = RigSession(); sample = sess.advance(post_z (12,)); sess.reset()."""

    post_names = [f"post_{p}" for p in POSTS]
    arm_names = [f"road_arm_{p}" for p in POSTS]

    def __init__(self, scene=None, sample_rate_hz=205.0, use_cache=True, dt=None, force_dt=None):
        self.sim = Simulator(scene or DEFAULT_SCENE, dt=dt, force_dt=force_dt,
                             external_drive=self._no_external)
        self.sample_period = 1.0 / sample_rate_hz
        self.substeps = max(1, int(round(self.sample_period / self.sim.dt)))
        if abs(self.substeps * self.sim.dt - self.sample_period) > 1e-9 * self.sample_period:
            raise ValueError(f"dt {self.sim.dt} does not divide the sample period "
                             f"{self.sample_period}: set the scene's solver.output_rate")
        self.envelope = load_envelope()
        b = self.sim.built
        self._posts = np.array([b.pr_names.index(n) for n in self.post_names])
        self._arms = np.array([b.rs_names.index(n) for n in self.arm_names])
        npr = len(b.pr_names)
        self._drive = np.zeros((self.substeps + 1, npr, 3))
        self._frac = np.arange(self.substeps + 1) / self.substeps
        self.settle_info = settle(self.sim, self._hold, use_cache=use_cache)
        self._settled = self.sim.snapshot()
        self.rest_angle = self.sample().arm_angle.copy()

    @staticmethod
    def _no_external(t):
        raise RuntimeError("RigSession drives the posts itself")

    def _hold(self, n):
        return np.zeros((n + 1, len(self.sim.built.pr_names), 3))

    @property
    def t(self):
        return self.sim.t

    @property
    def dt(self):
        return self.sim.dt

    def reset(self):
        self.sim.restore(self._settled)
        self.sim.steps = 0
        self.sim.begin_energy()

    def advance(self, post_z, n_samples=1):
        """Move the posts linearly to post_z (12,) m over the first sample, hold for the rest."""
        z1 = np.asarray(post_z, dtype=float)
        if z1.shape != (12,) or not np.all(np.isfinite(z1)):
            raise ValueError("post_z must be 12 finite displacements (m)")
        d = self._drive
        s = self.sim.state
        for k in range(n_samples):
            z0 = s.pr_s[self._posts, 0].copy()
            d[:] = 0.0
            if k == 0:
                d[:, self._posts, 0] = z0[None, :] + (z1 - z0)[None, :] * self._frac[:, None]
                d[:, self._posts, 1] = ((z1 - z0) / self.sample_period)[None, :]
            else:
                d[:, self._posts, 0] = z1[None, :]
            self.sim.advance(self.substeps, d)
        return self.sample()

    def sample(self):
        s = self.sim.state
        a, p = self._arms, self._posts
        return RigSample(t=self.t, arm_angle=s.rs_out[a, 0].copy(), arm_rate=s.rs_out[a, 1].copy(),
                         arm_torque=s.rs_out[a, 2].copy(), post_z=s.pr_s[p, 0].copy(),
                         post_v=s.pr_s[p, 1].copy(), post_force=s.pr_f[p].copy())

    def diagnostics(self):
        from nposts_sim.core.energy import energy_ratio
        s = self.sim.state
        cs = self.sim.cs
        return {"energy_ratio": float(energy_ratio(s.E)), "dt_s": self.dt,
                "max_penetration_m": float(np.max(cs.pair_max_pen)) if len(cs.pair_max_pen) else 0.0,
                "steps": int(self.sim.steps), "sim_time_s": self.t,
                "max_joint_gap_m": float(np.max(s.pin_gap)) if len(s.pin_gap) else 0.0}

    def body_poses(self):
        s = self.sim.state
        return {n: (s.x[i].copy(), _quat(s.R[i])) for i, n in enumerate(self.sim.built.body_names)}
