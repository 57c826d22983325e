# Edge timestamps of one shaft encoder within one EncoderBlock (time-interval method).
#
# Torsional vibration is measured from the times at which encoder edges pass, quantised to a
# counter clock (e.g. 80 MHz), not from a sampled count: see docs and the dsp layer.

# Shaft name, e.g. "input" (sun 1) or "output" (carrier 2).
string shaft

# Encoder lines per revolution [-], e.g. 1024.
uint32 lines_per_revolution

# Edges counted per line [-]: 1 (one channel, rising), 2 (one channel, both edges) or
# 4 (quadrature A/B, both edges). The angular pitch between edges is
# 2*pi / (lines_per_revolution * edges_per_line) [rad].
uint8 edges_per_line

# Direction of rotation over the block: +1 positive (counter-clockwise seen from the input),
# -1 negative, 0 unknown or reversing.
int8 direction

# Cumulative index of the first edge in this block since the counter started [-]; the edge
# with index n sits at shaft angle n * pitch, so consecutive blocks join without ambiguity.
int64 first_edge_index

# Counter value at each edge [ticks of EncoderBlock.counter_clock_hz], strictly increasing.
uint64[] edge_ticks
