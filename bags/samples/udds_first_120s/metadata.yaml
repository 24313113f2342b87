rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 120000000000
  starting_time:
    nanoseconds_since_epoch: 0
  message_count: 15541
  topics_with_message_count:
  - topic_metadata:
      name: /eco_record/config
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /driver/pedal_applied
      type: eco_msgs/msg/PedalDemand
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 2206
  - topic_metadata:
      name: /controller/state
      type: eco_msgs/msg/ControllerState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /engine/state
      type: eco_msgs/msg/EngineState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /drivetrain/state
      type: eco_msgs/msg/DrivetrainState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /wheel/state
      type: eco_msgs/msg/WheelState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /vehicle/state
      type: eco_msgs/msg/VehicleState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /road/state
      type: eco_msgs/msg/RoadState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /odom
      type: nav_msgs/msg/Odometry
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /dashboard
      type: eco_msgs/msg/Dashboard
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1201
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 121
  - topic_metadata:
      name: /driver/pedal_demand
      type: eco_msgs/msg/PedalDemand
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 1202
  - topic_metadata:
      name: /joy
      type: sensor_msgs/msg/Joy
      serialization_format: cdr
      offered_qos_profiles: ''
      type_description_hash: ''
    message_count: 0
  - topic_metadata:
      name: /eco_sim/config
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 1\n  reliability: reliable\n\
        \  durability: transient_local\n  deadline: &id001\n    sec: 9223372036\n\
        \    nsec: 854775807\n  lifespan: *id001\n  liveliness: automatic\n  liveliness_lease_duration:\
        \ *id001\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - udds_first_120s_0.mcap
  files:
  - path: udds_first_120s_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
    duration:
      nanoseconds: 120000000000
    message_count: 15541
  custom_data:
    eco_sim.config_sha256: da9c829b95019a36d73f385089ef66014f1011f78a116ce4f0115ad860f43873
    eco_sim.git_revision: 71bc28618eedd6afcda3fc850d8b0dac1c80e242
    eco_sim.driver: eco-cycle-follower cycle=config/cycles/udds.csv gains=config/drivers/cycle_follower.yaml
    eco_sim.step_ns: '5000000'
  ros_distro: jazzy
