# The analyser's judgement over one analysis window: which mesh harmonics excite
# translational or rotational vibration, against the predicted law.

# stamp: when the report was made (end of the window in the data's time base).
std_msgs/Header header

# Analysed window [start, end) in the data's time base.
builtin_interfaces/Time window_start
builtin_interfaces/Time window_end

# Frequency resolution of the analysis [Hz].
float64 resolution_hz

# The input speed the encoder measured over the window (or the nominal one without an
# encoder) [rpm]: through a run-up every window is read at its own speed.
float64 input_speed_rpm

# Config name the prediction came from.
string config_name

# One entry per (mesh family, harmonic, member).
HarmonicEntry[] entries

# Number of entries with an indeterminate measured class [-].
uint32 indeterminate_count

# Sequence gaps in the input seen so far [-] (blocks lost before this window).
uint32 gaps_detected

# True when every entry agrees with the predicted law.
bool all_agree

# The verdict on the law per stage and direction.
StageVerdict[] verdicts

# The window's verdict in one word: "contradicted" if any stage and direction is,
# "confirmed" if all are, else "inconclusive" ("" where no law was compared).
string verdict
