# Bag mapping for a foreign (lab) recording -> nposts_sim streams.
# Worked example, explained step by step in docs/bag-mapping.md.
#
# The lab's data logger publishes the 12 road-arm encoder angles as one
# std_msgs/msg/Float64MultiArray on /lab/arm_angles:
#   * in degrees,
#   * channels interleaved by station: data = [L1, R1, L2, R2, ..., L6, R6],
#   * right-side encoders are mounted mirrored, so they read the angle with inverted sign,
#   * every encoder was zeroed with the vehicle at rest, where theta is about 30 deg.
# The post LVDTs come as sensor_msgs/msg/JointState in mm with the lab's own joint names.
#
# Conversion for every joint:  value_SI = (sign * raw + offset) * unit_scale
#   (offset in the stream's own `units`; rates use sign * raw * unit_scale / s;
#    effort uses sign * raw * effort_scale)
version: 1
description: Lab N-post rig, DAQ export of run "shake_070mm_1.0Hz"
streams:
  lab_arms:                          # measured arm angles -> RigRecording.lab_arms
    topic: /lab/arm_angles
    type: Float64MultiArray          # JointState | Float64MultiArray | JointTrajectory
    # source of L1..L6, R1..R6 (Float64MultiArray: indices into data)
    joints: [0, 2, 4, 6, 8, 10, 1, 3, 5, 7, 9, 11]
    units: deg                       # deg | rad   (posts / post_cmd: mm | m)
    sign: [1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1]
    offset: 30.0                     # deg, added after the sign (scalar or 12 values)
    stamp: receive                   # Float64MultiArray has no header: bag receive time
  posts:                             # measured post displacement -> RigRecording.posts
    topic: /lab/lvdt
    type: JointState
    joints:                          # L1..R6 -> the lab's joint names (any order in the msg)
      L1: lvdt_lf1
      L2: lvdt_lf2
      L3: lvdt_lf3
      L4: lvdt_lf4
      L5: lvdt_lf5
      L6: lvdt_lf6
      R1: lvdt_rf1
      R2: lvdt_rf2
      R3: lvdt_rf3
      R4: lvdt_rf4
      R5: lvdt_rf5
      R6: lvdt_rf6
    units: mm
    effort_scale: 1000.0             # load cells log kN -> N
    required: false                  # read it if present, no error if absent
