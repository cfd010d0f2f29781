"""rig_node: the virtual N-post rig as a ROS 2 node, a thin shell around rig.console.RigConsole
(authority, setpoints, shaper, watchdog, admission, hydraulics) and rig.RigSession.

Inputs (one adapter each in msg_adapters): forward commands (Float64MultiArray), joint
trajectories, by-name setpoints (JointState). Outputs: post and road-arm JointStates,
/joint_states (every joint) and /clock once per sample, /diagnostics at 1 Hz, markers at about
20 Hz, robot_description (latched URDF). Services ~/reset, ~/pause, ~/step (step_samples) and
the topic ~/step_request (UInt32: N samples). Scenes with servo-hydraulic posts add a
valve-command input, the e-stop topic, the per-post hydraulic feedback once per sample, the
interlock state in /diagnostics and the services ~/estop, ~/hydraulics, ~/clear_trip; ideal-post
scenes create none of these. See docs/ros-interface.md for topics, QoS and units.
"""
import sys

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, String, UInt32
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters import AdapterError
from msg_adapters.diagnostics import ERROR, OK, STALE, WARN, diagnostic_array, status_msg
from msg_adapters.hydraulics import estop_requested, hydraulic_states_msg, hydraulics_level, valve_u_from_msg
from msg_adapters.joint_state import JointStateStream, setpoints_from_msg
from msg_adapters.joint_trajectory import trajectory_from_msg
from msg_adapters.markers import marker_array
from msg_adapters.post_commands import post_z_from_msg
from msg_adapters.serialized import split_ns
from msg_adapters.stamps import ClockStream, clock_msg, time_parts, time_s
from msg_adapters.urdf import rig_urdf
from nposts_sim.rig.console import ConsoleConfig, RigConsole
from nposts_sim.stages import Stages

from ._common import (CLOCK_QOS, COMMAND_READER_QOS, DIAGNOSTICS_QOS, ESTOP_LATCHED_QOS, ESTOP_QOS, LATCHED_QOS,
                      MARKER_QOS, STATE_QOS, GidSubscription, declare_parameter_table, run_node)

# name -> (default, description); the one place parameters are declared (config/rig_node.yaml).
PARAMETERS = {
    "scene": ("", "rig scene: name, path or '' for the default rig scene"),
    "mode": ("realtime", "realtime (wall clock) | fast (as fast as the solver) | lockstep (one sample per command)"),
    "publish_rate_hz": (0.0,
                        "samples (and state publications) per simulated second; 0 = the scene's rig's "
                        "(its rig file's sample_rate_hz, config/rig.yaml: 205)"),
    "command_timeout_s": (0.5, "watchdog and control-authority timeout (wall clock, s)"),
    "envelope_policy": ("clamp", "commands outside the post envelope: clamp | reject"),
    "watchdog_action": ("hold", "on command timeout (realtime): hold | neutral"),
    "neutral_speed_mps": (0.02, "watchdog neutral: speed of the ramp to mid-stroke (m/s)"),
    "max_command_age_s": (0.5, "stamped commands older than this (s, in the stamps' clock) are rejected"),
    "stamp_clock": ("sim", "header stamps: sim (simulation time) | ros (the node's ROS clock; realtime only)"),
    "step_samples": (1, "samples per ~/step call"),
    "marker_rate_hz": (20.0, "vehicle/markers publication rate (wall clock)"),
    "diagnostics_rate_hz": (1.0, "/diagnostics publication rate (wall clock)"),
    "frame_id": ("world", "fixed frame of the markers (REP-103, z up)"),
    "command_level": ("displacement", "hydraulic scenes: displacement (post inputs are servo setpoints) | "
                                      "valve (raw valve commands on valve_commands_topic)"),
    "post_commands_topic": ("rig/post_commands", "Float64MultiArray input"),
    "post_trajectory_topic": ("rig/post_trajectory", "JointTrajectory input"),
    "post_setpoints_topic": ("rig/post_setpoints", "JointState setpoint input"),
    "post_states_topic": ("rig/post_states", "JointState output, posts"),
    "road_arm_states_topic": ("vehicle/road_arm_states", "JointState output, road arms"),
    "joint_states_topic": ("joint_states", "JointState output, every joint (posts and arms) as "
                                           "joint_state_broadcaster; '' = none"),
    "robot_description_topic": ("robot_description", "std_msgs/String output (latched): URDF of vehicle and rig"),
    "markers_topic": ("vehicle/markers", "MarkerArray output"),
    "clock_topic": ("/clock", "rosgraph_msgs/Clock output, once per sample"),
    "diagnostics_topic": ("/diagnostics", "DiagnosticArray output"),
    "valve_commands_topic": ("rig/valve_commands", "Float64MultiArray input, one normalised valve command per post (hydraulic)"),
    "estop_topic": ("rig/estop", "std_msgs/Bool input, true = e-stop engaged (hydraulic)"),
    "hydraulic_states_topic": ("rig/hydraulic_states", "Float64MultiArray output, 9 quantities x the posts (hydraulic)"),
}
CONSOLE_PARAMETERS = ("mode", "command_timeout_s", "envelope_policy", "watchdog_action", "neutral_speed_mps",
                      "max_command_age_s", "command_level")
FAST_SLICE_S = 0.02  # fast mode and realtime catch-up: return to the executor after this much work
LEVELS = {"ok": OK, "warn": WARN, "error": ERROR, "stale": STALE}


class RigNode(Node):
    def __init__(self, session=None, **kwargs):
        super().__init__("rig_node", **kwargs)
        p = self.params = declare_parameter_table(self, PARAMETERS)
        if not p["publish_rate_hz"] >= 0.0:
            raise ValueError("publish_rate_hz must be > 0 (or 0: the scene's rig's rate)")
        if p["stamp_clock"] not in ("sim", "ros") or (p["stamp_clock"] == "ros" and p["mode"] != "realtime"):
            raise ValueError(f"stamp_clock must be sim, or ros in realtime mode; got {p['stamp_clock']!r} "
                             f"in mode {p['mode']!r}")
        ConsoleConfig(**{k: p[k] for k in CONSOLE_PARAMETERS}).check(hydraulic=True)  # before the settling
        if session is None:
            from nposts_sim.rig.session import RigSession
            session = RigSession(scene=p["scene"] or None, sample_rate_hz=p["publish_rate_hz"] or None,
                                 stages=Stages("rig_node"))
        self.session = session
        self.console = c = RigConsole(session, ConsoleConfig(**{k: p[k] for k in CONSOLE_PARAMETERS}),
                                      log=self._log, notify=lambda: self._publish_diagnostics(),
                                      on_sample=self._publish)
        self.mode, self.hydraulic = c.mode, c.hydraulic
        self._wall_stamps = p["stamp_clock"] == "ros"
        self.post_stream = JointStateStream(c.post_names)
        self.arm_stream = JointStateStream(c.arm_names)
        self.joint_stream = JointStateStream(c.post_names + c.arm_names)
        self.clock_stream = ClockStream()

        self.pub_clock = self.create_publisher(Clock, p["clock_topic"], CLOCK_QOS)
        self.pub_posts = self.create_publisher(JointState, p["post_states_topic"], STATE_QOS)
        self.pub_arms = self.create_publisher(JointState, p["road_arm_states_topic"], STATE_QOS)
        self.pub_joints = (self.create_publisher(JointState, p["joint_states_topic"], STATE_QOS)
                           if p["joint_states_topic"] else None)
        self.pub_diag = self.create_publisher(DiagnosticArray, p["diagnostics_topic"], DIAGNOSTICS_QOS)
        self.pub_markers = self.create_publisher(MarkerArray, p["markers_topic"], MARKER_QOS)
        self.create_publisher(String, p["robot_description_topic"], LATCHED_QOS).publish(
            String(data=rig_urdf(session.body_poses(), p["frame_id"])))
        self.subs = [self._input(Float64MultiArray, "post_commands_topic", self._on_commands),
                     self._input(JointTrajectory, "post_trajectory_topic", self._on_trajectory),
                     self._input(JointState, "post_setpoints_topic", self._on_setpoints)]
        self.create_service(Trigger, "~/reset", self._service(lambda _r: c.reset(), restart=True))
        self.create_service(SetBool, "~/pause", self._service(lambda r: c.pause(r.data)))
        self.create_service(Trigger, "~/step", self._service(lambda _r: self._step(p["step_samples"])))
        self.create_subscription(UInt32, "~/step_request", lambda m: self._step(int(m.data)), COMMAND_READER_QOS)
        if self.hydraulic:  # nothing of this exists for ideal posts
            self.pub_hyd = self.create_publisher(Float64MultiArray, p["hydraulic_states_topic"], STATE_QOS)
            self.subs.append(self._input(Float64MultiArray, "valve_commands_topic", self._on_valve, "valve"))
            estop = lambda m: c.set_estop(estop_requested(m), p["estop_topic"])  # noqa: E731
            self.create_subscription(Bool, p["estop_topic"], estop, ESTOP_QOS)
            # the latched reader does not match volatile publishers (the volatile reader above
            # takes them): that is by design, so its incompatible-QoS event is not a warning
            self.create_subscription(Bool, p["estop_topic"], estop, ESTOP_LATCHED_QOS,
                                     event_callbacks=SubscriptionEventCallbacks(
                                         incompatible_qos=lambda _e: self.get_logger().debug(
                                             "volatile e-stop publisher: read by the volatile reader")))
            self.create_service(Trigger, "~/estop", self._service(self._estop))
            self.create_service(SetBool, "~/hydraulics", self._service(lambda r: c.hydraulics(r.data)))
            self.create_service(Trigger, "~/clear_trip", self._service(lambda _r: c.clear_trip()))
        if self.mode == "realtime":
            self.create_timer(session.sample_period, lambda: c.tick_realtime(self._drain, FAST_SLICE_S))
        elif self.mode == "fast":
            self.create_timer(0.0, lambda: c.tick_fast(self._drain, FAST_SLICE_S, self.context.ok))
        self.create_timer(1.0 / p["diagnostics_rate_hz"], self._publish_diagnostics)
        self.create_timer(1.0 / p["marker_rate_hz"], self._publish_markers)
        Stages("rig_node").ready(
            f"mode={self.mode}, {session.sample_rate_hz} samples/s (solver step {session.dt:.4g} s), "
            f"envelope {c.envelope.describe()} ({p['envelope_policy']})"
            + (f"; servo-hydraulic posts, command level {c.level}, hydraulics {c.hyd['state']}"
               if self.hydraulic else "; ideal posts"))

    def _log(self, level: str, text: str) -> None:
        log = self.get_logger()  # one call site per severity: rclpy ties a site to one severity
        if level == "reject":
            log.warn(text, throttle_duration_sec=1.0)
        elif level == "error":
            log.error(text)
        elif level == "warn":
            log.warn(text)
        else:
            log.info(text)

    # --- inputs: admitted per publisher, coalesced, then decoded (RigConsole.select) ----------
    def _input(self, msg_type, topic_param: str, handler, level: str = "displacement"):
        topic = self.params[topic_param]

        def on_batch(batch):
            for i in self.console.select([(gid, wall) for _, gid, wall in batch], topic, level):
                raw, gid, wall = batch[i]
                try:
                    handler(sub.decode(raw), gid, wall, topic)
                except AdapterError as exc:
                    self.console.reject(exc.reason, topic, str(exc))
        sub = GidSubscription(self, msg_type, topic, COMMAND_READER_QOS, on_batch)
        return sub

    def _drain(self) -> None:
        for sub in self.subs:
            sub.drain()

    def _on_commands(self, msg, gid, wall, topic):
        self.console.command_posts(gid, topic, post_z_from_msg(msg, self.console.n), wall)

    def _on_valve(self, msg, gid, wall, topic):
        self.console.command_valve(gid, topic, valve_u_from_msg(msg, self.console.n))

    def _on_setpoints(self, msg, gid, wall, topic):
        idx, pos = setpoints_from_msg(msg, self.console.post_names)
        stamp = time_s(msg.header.stamp)
        age = 0.0 if stamp == 0.0 else self._stamp_now() - stamp
        self.console.command_setpoints(gid, topic, idx, pos, age, wall)

    def _on_trajectory(self, msg, gid, wall, topic):
        traj = trajectory_from_msg(msg, self.console.post_names, self.session.t)
        if self._wall_stamps and time_s(msg.header.stamp) != 0.0:  # wall stamp -> simulation time
            traj = traj._replace(start_s=traj.start_s - self._stamp_now() + self.session.t)
        self.console.command_trajectory(gid, topic, traj, time_s(msg.header.stamp) != 0.0)

    # --- time loop ------------------------------------------------------------------------
    def _stamp_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9 if self._wall_stamps else self.session.t

    def _publish(self, s) -> None:
        """One sample, as serialized messages filled in place (msg_adapters.serialized)."""
        sim = time_parts(s.t)
        stamp = split_ns(self.get_clock().now().nanoseconds) if self._wall_stamps else sim
        self.pub_clock.publish(self.clock_stream.msg(*sim))
        self.pub_posts.publish(self.post_stream.msg(*stamp, s.post_z, s.post_v, s.post_force))
        self.pub_arms.publish(self.arm_stream.msg(*stamp, s.arm_angle, s.arm_rate, s.arm_torque))
        if self.pub_joints is not None:
            self.pub_joints.publish(self.joint_stream.msg(*stamp, (s.post_z, s.arm_angle), (s.post_v, s.arm_rate),
                                                          (s.post_force, s.arm_torque)))
        if self.hydraulic:  # post_states above already are displacement, velocity, load cell
            self.pub_hyd.publish(hydraulic_states_msg(s.t, self.console.post_names, s.hydraulics))

    def _estop(self, _req):
        self.console.estop("e-stop (service ~/estop)")
        return True, self.console.hyd_text()

    def _step(self, n: int):
        ok, message, _samples = self.console.step(n)  # published as they are made
        if not ok:
            self.get_logger().warn(f"~/step of {n}: {message}")
        return ok, message

    def _service(self, action, restart=False):
        def serve(req, res):
            res.success, res.message = action(req)
            if restart and res.success:   # /clock restarts with the time
                self.pub_clock.publish(clock_msg(self.session.t))
            return res
        return serve

    # --- diagnostics and markers ------------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        c = self.console
        level, message, values = c.status()
        statuses = [status_msg(f"{self.get_name()}: simulation", "nposts_sim", LEVELS[level], message, values)]
        if self.hydraulic:
            level, message = hydraulics_level(c.hyd)
            statuses.append(status_msg(f"{self.get_name()}: hydraulics", "nposts_sim", level, message,
                                       c.hydraulics_values()))
        self.pub_diag.publish(diagnostic_array(self.session.t, statuses))

    def _publish_markers(self) -> None:
        if self.console.fault or self.pub_markers.get_subscription_count() == 0:
            return
        self.pub_markers.publish(marker_array(self.session.body_poses(), self.session.t,
                                              self.params["frame_id"]))


def main(args=None) -> int:
    return run_node("rig_node", RigNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
