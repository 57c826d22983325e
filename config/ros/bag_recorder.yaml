# Defaults of the bag_recorder node (`out` has no default: the bag directory to create).
/**:
  ros__parameters:
    topics: [/rig/rig_info, /rig/signals, /rig/encoders, /rig/tuning_report, /rig/spectrum, /diagnostics]
    config: ""                 # gear set to store in the bag (rig info carries it too)
    flush_period_s: 1.0        # finish the chunk in progress this often [s]
    split_size_mb: 0.0         # new storage file at this size [MB] (0: never)
    split_duration_s: 0.0      # new storage file after this long [s] (0: never)
