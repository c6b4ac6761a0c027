# What the arm is doing now, published by recognize_live on ~state at ~rate.
Header header                    # stamp: the latest sample's time; frame_id: the tool pose's frame
string label                     # the primitive in progress, or "idle"
float64 confidence               # vote share of the label, 0..1 (0 when idle)
float64 progress                 # how far through its nearest stored primitive the part has come, 0..1
time started                     # when the part in progress began (its first sample; 0 when idle)
bool has_prediction              # false when idle: predicted_end means nothing then
geometry_msgs/Pose predicted_end # where that stored primitive ends, carried to the part's start (header's frame)
bool moving                      # the arm moves now (speeds above the segmentation's thresholds)
string reason                    # why idle (still, a gap in the stream, an empty dataset), or "holding still"
ClassifiedSegment[] parts        # the parts finished since the stream (re)started; indices count its samples
uint32 samples                   # samples since the stream (re)started
uint32 dataset_size              # stored demonstrations compared with
float64 update_duration          # s the update took
