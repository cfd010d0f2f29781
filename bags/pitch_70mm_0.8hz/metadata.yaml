rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    nposts.status: complete
  duration:
    nanoseconds: 15000000000
  files:
  - duration:
      nanoseconds: 15000000000
    message_count: 9228
    path: pitch_70mm_0.8hz.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 9228
  relative_file_paths:
  - pitch_70mm_0.8hz.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 3076
    topic_metadata:
      name: /rig/post_commands
      offered_qos_profiles: []
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: 
        RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  - message_count: 3076
    topic_metadata:
      name: /rig/post_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 3076
    topic_metadata:
      name: /lab/road_arm_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  version: 9
