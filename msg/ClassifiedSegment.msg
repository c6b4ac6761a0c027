# One primitive found inside a longer recording, and what it was classified as.
uint32 start_index   # first sample of the segment (index into Demonstration.samples)
uint32 end_index     # one past its last sample (a Python slice: samples[start_index:end_index])
time start_time      # stamp of the first sample
time end_time        # stamp of the last sample (end_index - 1)
string label         # the label voted for
float64 confidence   # vote share of the label, 0..1
