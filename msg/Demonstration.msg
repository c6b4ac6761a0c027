# A demonstration: a time series of samples, optionally labelled.
Header header                 # stamp = start of the demonstration; frame_id = tool pose frame
string label                  # empty when unknown
string[] joint_names          # mico_joint_1..6, mico_joint_finger_1..2
DemonstrationSample[] samples
