# Device map: which channel of an openDAQ device is which rig channel (planetary-rig monitor).
#
#   planetary-rig monitor rig --source opendaq:daq.nd://192.168.1.20 \
#       --map config/maps/example_opendaq.yaml --record run
#
# `channel` names a device channel by its name (RefCh0), its signal's name (AI0) or the end
# of its global id (RefDev0/IO/AI/RefCh0); `planetary-rig monitor` lists the device's
# channels when one is missing. `scale` turns the device's values (its own unit, often V)
# into the unit given: a 100 mV/g accelerometer read in V is 98.0665 m/s^2 per V. The
# rate and the time come from the device's clock. The analyser needs sun1_acc_x and
# sun2_acc_x (housing accelerometers in the fixed frame, m/s^2); a tacho channel adds
# order tracking.
device:
  channels:
    - {channel: AI0, name: sun1_acc_x, unit: m/s^2, quantity: acceleration, scale: 98.0665}
    - {channel: AI1, name: sun2_acc_x, unit: m/s^2, quantity: acceleration, scale: 98.0665}
    - {channel: AI2, name: input_torque, unit: N*m, quantity: torque, scale: 20.0}
    - {channel: AI3, name: input_tacho, unit: V, quantity: other}
tachos:
  - {source: input_tacho, shaft: input, pulses_per_revolution: 1, edge: rising}
