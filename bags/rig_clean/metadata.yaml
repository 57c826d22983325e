rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 2050000000
  starting_time:
    nanoseconds_since_epoch: 1800000000000000000
  message_count: 43
  topics_with_message_count:
  - topic_metadata:
      name: /rig/rig_info
      type: planetary_rig_msgs/msg/RigInfo
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5534a438f8153e53e05b1429e93dc82dcd1546d9a716648a3ac0b6b6db76e031
    message_count: 1
  - topic_metadata:
      name: /rig/signals
      type: planetary_rig_msgs/msg/SignalBlock
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_dcd7bb8cf3ddaacc9e3a97d7c003814309ffcea42ccc9cffecf74f78a9b66506
    message_count: 21
  - topic_metadata:
      name: /rig/encoders
      type: planetary_rig_msgs/msg/EncoderBlock
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 5
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_562e3592ba90646d7ef62608ebdda6ac1ab3dcf5556d8c75ccd347d645977a50
    message_count: 21
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - rig_clean_0.mcap
  files:
  - path: rig_clean_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1800000000000000000
    duration:
      nanoseconds: 2050000000
    message_count: 43
  custom_data:
    chunk_compression: zstd
  ros_distro: jazzy
