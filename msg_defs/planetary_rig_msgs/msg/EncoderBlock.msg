# One block of encoder edge timestamps for all shaft encoders of a rig.

# stamp: time of counter tick window_start_ticks (the start of the block's time window).
std_msgs/Header header

# Per-publisher block counter: +1 per block, starting at 0 (see SignalBlock.sequence).
uint64 sequence

# Frequency of the counter clock that timestamps the edges [Hz], e.g. 80e6.
float64 counter_clock_hz

# Time of counter tick 0 (the counter's epoch), so ticks convert to absolute time:
# t = counter_epoch + ticks / counter_clock_hz.
builtin_interfaces/Time counter_epoch

# The block covers counter ticks [window_start_ticks, window_end_ticks): a shaft without
# edges in that window was really still, not lost.
uint64 window_start_ticks
uint64 window_end_ticks

# One entry per shaft encoder.
EncoderEdges[] shafts
