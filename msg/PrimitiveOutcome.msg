# What became of one primitive of a PerformAction goal.
string label
bool success
string message               # "performed" (with notes: scaled, slowed), or why not
string recognized            # the classifier's label of its part of the recording; "" if none
float64 tracking_error_rms   # m
float64 tracking_error_max   # m
float64 seconds              # from its start to its end
float64 scale                # of the demonstrated displacement (1: whole; 0.5 at least)
uint32 start_index           # its samples in the result's recording: performed.samples[start_index:end_index]
uint32 end_index
bool repositioned            # the hand was first moved to a start from which the primitive fits
float64 reposition_distance  # m that move went (0: none)
float64 reposition_seconds   # s it took
uint32 reposition_start_index  # its samples in the result's recording, apart from the primitive's (0, 0: none)
uint32 reposition_end_index
