# Import map: which column of a measured file is which rig channel (planetary-rig import).
#
#   planetary-rig import run.csv --config rig --map config/maps/example_daq.yaml --out BAG
#
# `source` is a CSV column name (header row), a WAV channel number (0-based) or an NPZ array
# name. `scale` turns the raw values into the unit given (e.g. 9.80665 for g). A WAV's
# integer PCM (8 to 32 bit) reads as a fraction of full scale, so its scale is the sensor's
# full-scale value in the unit (e.g. 4 g full scale: 39.2266 for m/s^2). The analyser needs
# sun1_acc_x and sun2_acc_x (housing accelerometers in the fixed frame, m/s^2); encoder
# edges (NPZ only) add order tracking and the rotational judgement, a tacho's pulses order
# tracking (and rotation under half its pulses a revolution).
sample_rate_hz: 25600.0        # CSV without a time column, NPZ without a sample_rate_hz array
time_column: time_s            # uniform sample times [s]; remove for a file without one
start_time: 2026-05-04T10:00:00Z   # wall time of time 0 of the file (ISO 8601, UTC)
channels:
  - {source: acc_sun1_x, name: sun1_acc_x, unit: m/s^2, quantity: acceleration, scale: 9.80665}
  - {source: acc_sun1_y, name: sun1_acc_y, unit: m/s^2, quantity: acceleration, scale: 9.80665}
  - {source: acc_sun2_x, name: sun2_acc_x, unit: m/s^2, quantity: acceleration, scale: 9.80665}
  - {source: torque_in, name: input_torque, unit: N*m, quantity: torque}
# encoders:                    # NPZ arrays of edge times [s] (every edge, in order)
#   - {source: input_edges_s, shaft: input, lines_per_revolution: 1024, edges_per_line: 4,
#      counter_clock_hz: 80000000.0}
# tachos:                      # a pulse channel (CSV column, WAV channel, NPZ array) per shaft
#   - {source: tacho_in, shaft: input, pulses_per_revolution: 1, edge: rising}
#     # threshold, hysteresis: in the file's values (a WAV's PCM as a fraction of full
#     # scale); default halfway between the 1st and 99th percentiles, a fifth of that span

# A bag of another writer instead of a file (planetary-rig import BAG ...): a `topics`
# section replaces `channels`. Per-sample topics map fields (dotted paths); block topics
# map rows of a numeric array (channels x samples, as a MultiArray's layout.dim says).
# topics:
#   - topic: /imu/sun1                     # sensor_msgs/msg/Imu, one message a sample
#     fields:
#       - {field: linear_acceleration.x, name: sun1_acc_x, unit: m/s^2, quantity: acceleration}
#   - topic: /daq/block                    # std_msgs/msg/Float64MultiArray blocks
#     sample_rate_hz: 25600.0
#     rows_total: 4                        # channels a block holds, if layout.dim is empty
#     rows:
#       - {row: 0, name: sun2_acc_x, unit: m/s^2, quantity: acceleration}
