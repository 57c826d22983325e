# Measured against predicted tuning class of one (mesh family, harmonic, member), part of a
# TuningReport.

string EXCITED_T="TE"
string SUPPRESSED_T="TS"
string INDETERMINATE_T="T?"
string EXCITED_R="RE"
string SUPPRESSED_R="RS"
string INDETERMINATE_R="R?"

# Mesh-frequency family (stage whose mesh frequency this is a harmonic of) [-], 1-based.
uint8 stage

# Harmonic order l [-].
uint16 harmonic

# Member whose response was measured, e.g. "sun1", "sun2", "carrier2".
string member

# Frequency of the harmonic l * f_mesh at the analysed window's mean speed [Hz].
float64 frequency_hz

# Channels that fed the translational and rotational judgement, e.g. "sun1_acc_x",
# "input_encoder".
string translational_channel
string rotational_channel

# Measured classes: "TE" / "TS" / "T?" and "RE" / "RS" / "R?" (? = indeterminate).
string translational
string rotational

# Predicted classes from the tooth counts: "TE"/"TS" and "RE"/"RS".
string predicted_translational
string predicted_rotational

# Peak amplitudes at the harmonic in the channels' units (translational: the largest of the
# fixed-frame lines l*f_mesh and l*f_mesh +/- f_carrier).
float64 translational_amplitude
string translational_unit
float64 rotational_amplitude
string rotational_unit

# Signal-to-noise ratio against the local noise floor [dB].
float64 translational_snr_db
float64 rotational_snr_db

# True when every determinate measured class equals its prediction.
bool agree
