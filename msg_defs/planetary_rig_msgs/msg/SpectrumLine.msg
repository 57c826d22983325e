# One judged line of a member in one direction, part of a Spectrum: where it was read, how
# strong, and what the analysis made of it against the predicted law.

# Mesh-frequency family (stage) [-], 1-based, and harmonic order l [-].
uint8 stage
uint16 harmonic

# Where the line was read [Hz] (translation: the stronger of l f_m + f_c and |l f_m - f_c|).
float64 frequency_hz

# Fitted peak amplitude in `unit` of `channel` (a rotational line the torque sensor judged is
# in N m of "input_torque"), and 20 log10(amplitude / 1 unit) [dB].
float64 amplitude
float64 amplitude_db
string unit
string channel

# Signal-to-noise ratio against the local floor [dB].
float64 snr_db

# Measured and predicted classes ("TE", "TS", "T?", "RE", "RS", "R?"; predicted "" where the
# law does not predict the line).
string measured
string predicted

# "tuning", "error", "suppressed", "missing", "indeterminate", or "" (not predicted).
string cause

# Which of the Spectrum's mark arrays shows the line: "tuning", "error", "suppressed",
# "missing" or "undecided" (indeterminate or not predicted).
string mark
