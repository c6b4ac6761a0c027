# One answer of the classify_action node, published on ~result for dashboards
# and logs (every answer, successful or not).
Header header                 # stamp: when the answer was given
uint32 id                     # of the classification, for ConfirmAction; 0 when it cannot be confirmed
string trigger                # "service" (a ClassifyAction call) or "arrival" (~classify_on_arrival)
bool success
string message                # the reason when not successful
string label
float64 confidence            # vote share of the label, 0..1
string[] neighbour_labels     # the neighbours that voted, nearest first
float64[] neighbour_distances # DTW cost / sum of the two lengths, same order
string[] neighbour_sources    # where each neighbour was read from (file:line), same order
uint32 k                      # neighbours asked for
string method                 # dtw or bins
uint32 dataset_size           # stored demonstrations compared with
uint32 samples                # samples of the classified demonstration
float64 duration              # s spent classifying inside the node
ClassifiedSegment[] segments  # one per primitive found, when segmenting
