#!/usr/bin/env bash
# The main job, headless. Until the simulator and the live service exist it
# runs the offline evaluator on the embedded default dataset (leave-one-out)
# and prints the confusion matrix.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
echo "classify_action: leave-one-out over the embedded default dataset"
echo "(data/default_demonstrations.csv, synthetic stand-in; see README)"
echo
rosrun lfd_actions classify_action -d "$root/data/default_demonstrations.csv" --cross-validate
