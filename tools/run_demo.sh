#!/usr/bin/env bash
# make demo: the main job, headless. A private ROS master on a free port,
# the simulated arm, the ClassifyAction service on a copy of the default
# dataset, and the scripted demonstrator performing each primitive twice
# (launch/demo.launch); demo_report classifies each demonstration as it
# appears, prints the table and teaches one correction; the launch runs on
# until the report is done (a demonstrator that ends must not take the
# classifier with it before the last confirmation). Ends cleanly; exit
# status 0 only if everything worked. Runs inside ./env.sh.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
port="$(python -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$port"
export ROS_LOG_DIR="$work/log"
count="${DEMO_COUNT:-2}"
cp "$root/data/default_demonstrations.csv" "$work/dataset.csv"
echo "make demo: the simulated MICO, /classify_action on a copy of data/default_demonstrations.csv"
echo "($(wc -l < "$work/dataset.csv") demonstrations) and the scripted demonstrator ($count of each primitive)."
echo "ROS master on port $port; the launch's log: $work/launch.log (kept if anything fails)"
echo
setsid roslaunch -p "$port" lfd_actions demo.launch "dataset:=$work/dataset.csv" \
  "performed:=$work/performed.csv" "count:=$count" "seed:=${DEMO_SEED:-7}" \
  end_with_demonstrator:=false >"$work/launch.log" 2>&1 &
launcher=$!
stop_launch() {
  kill -INT -- "-$launcher" 2>/dev/null
  for _ in $(seq 150); do pgrep -g "$launcher" >/dev/null || break; sleep 0.1; done
  pkill -KILL -g "$launcher" 2>/dev/null
  wait "$launcher" 2>/dev/null
}
trap 'stop_launch; exit 130' INT TERM
for _ in $(seq 300); do
  rostopic list >/dev/null 2>&1 && break
  kill -0 "$launcher" 2>/dev/null || break
  sleep 0.1
done
rosrun lfd_actions demo_report "_performed:=$work/performed.csv" "_dataset:=$work/dataset.csv" \
  "_expected:=$((4 * count))" "_timeout:=180.0" __name:=demo_report
status=$?
# The last step: what was demonstrated, performed back from wherever the arm is, each
# performance named by the classifier (docs/perform.md).
if [ "$status" -eq 0 ]; then
  echo
  echo "Performing lift, push, sweep and grasp from where the arm is (perform_action), each named by /classify_action:"
  rosrun lfd_actions perform lift push sweep grasp --require-recognized --timeout 60
  status=$?
fi
stop_launch
if [ "$status" -eq 0 ]; then
  rm -rf "$work"
  echo
  echo "make demo: done, everything stopped"
  exit 0
fi
echo "make demo FAILED (exit $status); the launch's log: $work/launch.log" >&2
tail -n 20 "$work/launch.log" >&2
exit 1
