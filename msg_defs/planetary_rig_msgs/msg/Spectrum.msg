# A calibrated amplitude spectrum of one channel, for live plots.

# stamp: end of the analysed window.
std_msgs/Header header

# Channel name and its unit (amplitudes are in that unit).
string channel
string unit

# Window function used: "hann", "flattop", ...
string window

# Uniform frequency axis: bin i is at frequency_start_hz + i * frequency_step_hz [Hz].
float64 frequency_start_hz
float64 frequency_step_hz

# Peak amplitude per bin in the channel's unit (a sinusoid of amplitude A reads A).
float32[] amplitudes
