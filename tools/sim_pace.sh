#!/usr/bin/env bash
# How far the simulators fell behind the wall clock between two times, from
# what mico_sim logged ("keeping up with real time again (at worst Nx; S s of
# simulated time given up)", one line per episode of falling behind).
#
#   tools/sim_pace.sh SINCE UNTIL [LOG_DIR]
#
# SINCE and UNTIL as the logs write them, UTC ("2026-12-25 05:57:00");
# LOG_DIR defaults to ~/.ros/log (where rostest's nodes log). Prints the
# episodes, the worst and the median worst speed (x the factor asked), how
# many went below half of it, and the simulated seconds given up in all.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 SINCE UNTIL [LOG_DIR]" >&2; exit 2; }
since="$1"; until="$2"; logs="${3:-${ROS_HOME:-$HOME/.ros}/log}"
[ -d "$logs" ] || { echo "$0: no log directory $logs" >&2; exit 1; }
find "$logs" -name '*.log' -newermt "$since" -print0 2>/dev/null \
  | xargs -0 -r grep -h 'keeping up with real time again' 2>/dev/null \
  | sed -n 's/.*\(20[0-9][0-9]-[0-9-]* [0-9:]*\),[0-9]*: .*at worst \([0-9.]*\)x; \([0-9.]*\) s of simulated time given up.*/\1|\2 \3/p' \
  | awk -F'|' -v s="$since" -v e="$until" '$1 >= s && $1 <= e {print $2}' | sort -n \
  | awk '{w[NR] = $1; lost += $2; if ($1 < 0.5) low++}
         END {if (!NR) {print "no episode of falling behind"; exit}
              printf "%d episodes; worst %sx, median worst %sx; %d below 0.5x; %.1f simulated s given up\n",
                     NR, w[1], w[int((NR + 1) / 2)], low, lost}'
