# One block of uniformly sampled signals from one publisher (a DAQ frame).
#
# Samples are float32: a 24-bit DAQ delivers about 120 dB of dynamic range and float32
# carries 144 dB per sample (more after FFT processing gain), so float32 loses nothing a
# real rig measures, while it halves DDS bandwidth and bag size against float64
# (16 channels at 51.2 kHz in 100 ms blocks: 320 KiB instead of 640 KiB). Channels here are
# vibration quantities about the nominal motion (accelerations, torques, small angles), never
# absolute accumulated shaft angle; absolute angle travels as integer encoder ticks in
# EncoderBlock, where float32 rounding would matter.

# stamp: time of the first sample (sample 0 of every channel). frame_id: frame of the
# directional channels, "housing" (fixed frame) for the rig's accelerometers.
std_msgs/Header header

# Per-publisher block counter: +1 per block, starting at 0 when the publisher starts.
# A jump means lost blocks; a drop back to 0 means the publisher restarted.
uint64 sequence

# Sample rate of every channel [Hz]. The time of sample i is header.stamp + i / sample_rate_hz.
float64 sample_rate_hz

# Samples per channel in this block [-]. len(data) == len(channel_names) * samples_per_channel.
uint32 samples_per_channel

# Channel names, e.g. "sun1_acc_x" (one per channel, unique within the block).
string[] channel_names

# SI unit per channel, e.g. "m/s^2", "N*m", "rad", "m".
string[] units

# Physical quantity per channel, e.g. "acceleration", "torque", "angle", "displacement".
string[] quantities

# Samples, channel-major: sample i of channel c is data[c * samples_per_channel + i],
# in the channel's unit.
float32[] data
