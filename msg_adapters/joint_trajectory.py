"""trajectory_msgs/JointTrajectory -> Trajectory, sampled as joint_trajectory_controller does.

Interpolation per segment (ros2_controllers joint_trajectory_controller, "splines"):
both ends with positions only -> linear; with velocities -> cubic Hermite; with velocities
and accelerations -> quintic. Before the first point the controller interpolates from the
state at the trajectory start (the current posts) to the first point; before the start time
it holds the current state; after the last point it holds the last point. Partial goals
(a subset of the joints) are rejected, as the controller does by default.
"""
from typing import NamedTuple, Optional

import numpy as np
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from .errors import AdapterError
from .stamps import duration_msg, duration_s, time_msg, time_s

__all__ = ["Trajectory", "trajectory_from_msg", "msg_from_trajectory", "sample_trajectory"]


class Trajectory(NamedTuple):
    start_s: float                 # time (s) at which time_from_start = 0
    times: np.ndarray              # (k,) time_from_start (s), strictly increasing, >= 0
    positions: np.ndarray          # (k, n) m
    velocities: Optional[np.ndarray]     # (k, n) m/s or None (linear)
    accelerations: Optional[np.ndarray]  # (k, n) m/s^2 or None (cubic)

    @property
    def end_s(self) -> float:
        return self.start_s + float(self.times[-1])


def _field(points, name, n):
    sizes = {len(getattr(p, name)) for p in points}
    if sizes == {0}:
        return None
    if sizes != {n}:
        raise AdapterError("wrong_length", f"every point needs 0 or {n} {name}, got sizes {sorted(sizes)}")
    a = np.array([getattr(p, name) for p in points], dtype=float)
    if not np.all(np.isfinite(a)):
        raise AdapterError("non_finite", f"NaN/Inf in {name}")
    return a


def trajectory_from_msg(msg: JointTrajectory, joint_names, now_s: float) -> Trajectory:
    """Validate and reorder to joint_names; header.stamp 0 means start now (now_s)."""
    names = list(msg.joint_names)
    lookup = {n: i for i, n in enumerate(names)}
    unknown = [n for n in names if n not in set(joint_names)]
    if unknown:
        raise AdapterError("unknown_joint", f"unknown joints {unknown}")
    if len(lookup) != len(names):
        raise AdapterError("duplicate_joint", "a joint name appears twice")
    if len(names) != len(joint_names):
        raise AdapterError("wrong_length", f"partial goal: {len(names)} of {len(joint_names)} joints")
    if not msg.points:
        raise AdapterError("wrong_length", "trajectory has no points")
    n = len(names)
    pos = _field(msg.points, "positions", n)
    if pos is None:
        raise AdapterError("wrong_length", "points need positions")
    vel = _field(msg.points, "velocities", n)
    acc = _field(msg.points, "accelerations", n)
    if acc is not None and vel is None:
        raise AdapterError("wrong_length", "accelerations need velocities")
    times = np.array([duration_s(p.time_from_start) for p in msg.points])
    if times[0] < 0.0 or np.any(np.diff(times) <= 0.0):
        raise AdapterError("bad_time", "time_from_start must be >= 0 and strictly increasing")
    order = [lookup[j] for j in joint_names]
    stamp = time_s(msg.header.stamp)
    start = now_s if stamp == 0.0 else stamp
    pick = (lambda a: None if a is None else a[:, order])
    return Trajectory(start, times, pos[:, order], pick(vel), pick(acc))


def msg_from_trajectory(joint_names, times, positions, velocities=None, accelerations=None,
                        start_s: float = 0.0) -> JointTrajectory:
    msg = JointTrajectory()
    msg.header.stamp = time_msg(start_s)
    msg.joint_names = list(joint_names)
    for k, t in enumerate(times):
        p = JointTrajectoryPoint()
        p.positions = np.asarray(positions[k], dtype=float).tolist()
        if velocities is not None:
            p.velocities = np.asarray(velocities[k], dtype=float).tolist()
        if accelerations is not None:
            p.accelerations = np.asarray(accelerations[k], dtype=float).tolist()
        p.time_from_start = duration_msg(float(t))
        msg.points.append(p)
    return msg


def _segment(T, s, q0, q1, v0=None, v1=None, a0=None, a1=None):
    """Position and velocity at s in [0, T] of the JTC segment polynomial."""
    if v0 is None:  # linear
        return q0 + (q1 - q0) * (s / T), (q1 - q0) / T
    if a0 is None:  # cubic Hermite
        c2 = (3.0 * (q1 - q0) - (2.0 * v0 + v1) * T) / T**2
        c3 = (2.0 * (q0 - q1) + (v0 + v1) * T) / T**3
        return q0 + s * (v0 + s * (c2 + s * c3)), v0 + s * (2.0 * c2 + 3.0 * s * c3)
    T2 = T * T
    c2 = 0.5 * a0
    c3 = (-20.0 * q0 + 20.0 * q1 - 3.0 * a0 * T2 + a1 * T2 - 12.0 * v0 * T - 8.0 * v1 * T) / (2.0 * T**3)
    c4 = (30.0 * q0 - 30.0 * q1 + 3.0 * a0 * T2 - 2.0 * a1 * T2 + 16.0 * v0 * T + 14.0 * v1 * T) / (2.0 * T**4)
    c5 = (-12.0 * q0 + 12.0 * q1 - a0 * T2 + a1 * T2 - 6.0 * v0 * T - 6.0 * v1 * T) / (2.0 * T**5)
    q = q0 + s * (v0 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    v = v0 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
    return q, v


def sample_trajectory(traj: Trajectory, t: float, start_position, start_velocity=None):
    """(position (n,), velocity (n,)) at time t; start_* is the state when the goal arrived."""
    q_start = np.asarray(start_position, dtype=float)
    n = q_start.shape[0]
    v_start = np.zeros(n) if start_velocity is None else np.asarray(start_velocity, dtype=float)
    tau = t - traj.start_s
    V, A = traj.velocities, traj.accelerations
    if tau < 0.0:
        return q_start.copy(), np.zeros(n)
    k = int(np.searchsorted(traj.times, tau, side="right"))  # first point strictly after tau
    if k >= traj.times.size or t >= traj.end_s:
        return traj.positions[-1].copy(), np.zeros(n)
    if k == 0:  # from the start state to the first point
        T, s = float(traj.times[0]), tau
        q0, v0, a0 = q_start, v_start, np.zeros(n)
    else:
        T, s = float(traj.times[k] - traj.times[k - 1]), tau - float(traj.times[k - 1])
        q0 = traj.positions[k - 1]
        v0 = None if V is None else V[k - 1]
        a0 = None if A is None else A[k - 1]
    q1 = traj.positions[k]
    v1 = None if V is None else V[k]
    a1 = None if A is None else A[k]
    if V is None:
        return _segment(T, s, q0, q1)
    if A is None:
        return _segment(T, s, q0, q1, v0, v1)
    return _segment(T, s, q0, q1, v0, v1, a0, a1)
