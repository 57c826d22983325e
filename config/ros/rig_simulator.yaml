# Defaults of the rig_simulator node (ROS 2 params file; `--params-file` this, or override
# single values with `-p name:=value`; floats need their point: 10.0, not 10).
/**:
  ros__parameters:
    config: rig                # bundled gear set (model1, model2, model3, rig) or a YAML path
    sample_rate_hz: 25600.0    # DAQ rate [Hz]
    block_duration_s: 0.05     # samples per message [s]: divides the analyser's 0.25 s hop, so
                               # every window ends with a block (no wait for the next)
    real_time: true            # paced to the wall clock; false: as fast as possible
    publish_clock: false       # publish /clock (sim time; data stamps then start at 0)
    measured_like: false       # gear errors, drive speed ripple, sensor noise (seeded)
    seed: 0                    # seed of noise and errors
    duration_s: 0.0            # stop after this many seconds (0: run until stopped)
    harmonics: 5               # analysed harmonics: the sample rate must cover them
    wait_for_subscribers: 0    # hold the stream until this many subscribers matched
    reference_channels: true   # also publish the model's own member motions
