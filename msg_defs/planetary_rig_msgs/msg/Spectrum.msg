# A calibrated amplitude spectrum of one central member's vibration in one direction, the one
# its lines were judged on, with those lines, for live plots.

# stamp: end of the analysed window.
std_msgs/Header header

# Whose vibration ("sun1", "sun2"), which way ("translational" or "rotational"), read from
# which channel ("sun1_acc_x"; rotation: "input_encoder", as angular acceleration), and the
# amplitudes' unit ("m/s^2", "rad/s^2").
string member
string direction
string channel
string unit

# Window function used: "hann", "flattop", ...
string window

# True when the window was order-tracked: the bins are then uniform in orders of the input
# shaft, given in Hz at the window's mean input speed.
bool order_tracked

# The window's mean input speed [rpm].
float64 speed_rpm

# Uniform frequency axis: bin i is at frequency_start_hz + i * frequency_step_hz [Hz].
float64 frequency_start_hz
float64 frequency_step_hz

# Peak amplitude per bin in the unit (a sinusoid of amplitude A reads A).
float32[] amplitudes

# The same axis and levels as arrays a plot can pair by index: each bin's frequency [Hz] and
# 20 log10(amplitude / 1 unit) [dB] (-300 for an empty bin).
float32[] frequencies_hz
float32[] amplitudes_db

# The member's judged lines in this direction.
SpectrumLine[] lines

# Marks of the judged lines on the spectrum's own bins, one array per class of line: the
# level [dB] at each such line's bin and its two neighbours, NaN elsewhere (what a plot
# that pairs arrays by index can colour). tuning: excited as the law predicts; error:
# excited though predicted suppressed (gear errors); suppressed: as predicted; missing:
# predicted excited, not found; undecided: indeterminate or not predicted.
float32[] tuning_db
float32[] error_db
float32[] suppressed_db
float32[] missing_db
float32[] undecided_db
