# Parameters of rig_node (nposts_sim/nodes/rig_node.py, PARAMETERS: the one place they are
# declared, all read-only). Use: rig_node --ros-args --params-file config/rig_node.yaml
# Topic names are relative (namespaces work), except the ROS-wide /clock and /diagnostics.
# The key /** matches the node under any name and namespace (e.g. -r __ns:=/cell1); a plain
# "rig_node:" key would be silently ignored once the node runs in a namespace.
/**:
  ros__parameters:
    scene: ""                 # rig scene: name, path, or "" for the default rig scene
    mode: realtime            # realtime (paced to the wall clock) | fast (as fast as the solver, time on /clock)
                              # | lockstep (one sample per accepted command message)
    publish_rate_hz: 0.0      # samples per simulated second; one state message + one /clock per sample
                              # (0 = the scene's rig's sample_rate_hz: 205 on config/rig.yaml, the lab's)
    command_timeout_s: 0.5    # wall clock: watchdog (realtime) and control-authority timeout
    envelope_policy: clamp    # commands beyond the post stroke (+-0.15 m): clamp | reject (counted either way);
                              # speed 1.0 m/s and accel 30 m/s^2 are enforced by the command shaper
    watchdog_action: hold     # realtime, no command for command_timeout_s: hold | neutral (ramp to mid-stroke)
    neutral_speed_mps: 0.02   # watchdog neutral: the posts ramp to mid-stroke at this speed (m/s)
    max_command_age_s: 0.5    # stamped commands older than this (in the stamps' clock) are rejected
    lease_s: 5.0              # ~/acquire: the lease lasts this long (wall clock) after the acquire and every command
    stamp_clock: sim          # header stamps: sim (simulation time) | ros (the ROS clock = wall time; realtime only)
    step_samples: 1           # samples per ~/step call (or publish N on ~/step_request, std_msgs/UInt32)
    marker_rate_hz: 20.0      # vehicle/markers, wall clock
    diagnostics_rate_hz: 1.0  # /diagnostics, wall clock
    frame_id: world           # fixed frame of the markers (REP-103: x forward, y left, z up)
    command_level: displacement  # servo-hydraulic scenes only: displacement (the post inputs are the servo
                              # setpoints) | valve (12 normalised valve commands on valve_commands_topic);
                              # the inputs of the other level are rejected (wrong_level). Ideal posts: displacement
    post_commands_topic: rig/post_commands        # std_msgs/Float64MultiArray in
    post_trajectory_topic: rig/post_trajectory    # trajectory_msgs/JointTrajectory in
    post_setpoints_topic: rig/post_setpoints      # sensor_msgs/JointState in
    post_states_topic: rig/post_states            # sensor_msgs/JointState out
    road_arm_states_topic: vehicle/road_arm_states  # sensor_msgs/JointState out
    joint_states_topic: joint_states              # sensor_msgs/JointState out, posts and arms ("" = none)
    robot_description_topic: robot_description    # std_msgs/String out (latched): URDF of vehicle and rig
    markers_topic: vehicle/markers                # visualization_msgs/MarkerArray out
    clock_topic: /clock                           # rosgraph_msgs/Clock out
    diagnostics_topic: /diagnostics               # diagnostic_msgs/DiagnosticArray out
    # servo-hydraulic scenes only (none of these exist for ideal posts):
    valve_commands_topic: rig/valve_commands      # std_msgs/Float64MultiArray in, 12 valve commands in [-1, 1]
    estop_topic: rig/estop                        # std_msgs/Bool in, true = e-stop engaged
    hydraulic_states_topic: rig/hydraulic_states  # std_msgs/Float64MultiArray out: 9 quantities x 12 posts
