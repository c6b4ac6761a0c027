#!/usr/bin/env bash
# make demo: the main job, headless. A private ROS master on a free port,
# the simulated arm, the ClassifyAction service on a copy of the default
# dataset, and the scripted demonstrator performing each primitive twice
# (launch/demo.launch); demo_report classifies each demonstration as it
# appears, prints the table and teaches one correction; the launch runs on
# until the report is done and perform_action has performed each primitive back
# from where the arm is (a demonstrator that ends must not take the
# classifier with it before the last confirmation). Then, in a launch of its
# own, the demonstrator performs one chain while recognize_live names each part
# as it goes (demo_report ~live prints the label as it changes, then the
# chain's final partition). Ends cleanly; exit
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
start_launch() {  # demo.launch with these arguments, its output in $1
  local log="$1"; shift
  setsid roslaunch -p "$port" lfd_actions demo.launch "$@" end_with_demonstrator:=false >"$log" 2>&1 &
  launcher=$!
  for _ in $(seq 300); do
    rostopic list >/dev/null 2>&1 && break
    kill -0 "$launcher" 2>/dev/null || break
    sleep 0.1
  done
}
start_launch "$work/launch.log" "dataset:=$work/dataset.csv" "performed:=$work/performed.csv" \
  "count:=$count" "seed:=${DEMO_SEED:-7}"
stop_launch() {
  kill -INT -- "-$launcher" 2>/dev/null
  for _ in $(seq 150); do pgrep -g "$launcher" >/dev/null || break; sleep 0.1; done
  pkill -KILL -g "$launcher" 2>/dev/null
  wait "$launcher" 2>/dev/null
  # roslaunch starts each node (and the master) in a session of its own: what a killed
  # roslaunch left behind is found by the log directory every one of them was given.
  pkill -KILL -f -- "__log:=$ROS_LOG_DIR/" 2>/dev/null
}
trap 'stop_launch; exit 130' INT TERM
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

# Live recognition (recognize_live): the demonstrator performs one chain while the
# live label is printed as it changes, then the chain's final partition.
if [ "$status" -eq 0 ]; then
  echo
  cp "$root/data/default_demonstrations.csv" "$work/live_dataset.csv"
  start_launch "$work/live.log" "dataset:=$work/live_dataset.csv" "performed:=$work/chain.csv" \
    count:=1 chain:=true primitives:=lift,sweep,grasp "seed:=${DEMO_SEED:-7}" live:=true perform:=false
  rosrun lfd_actions demo_report _live:=true "_performed:=$work/chain.csv" \
    "_dataset:=$work/live_dataset.csv" "_timeout:=180.0" __name:=demo_report
  status=$?
  stop_launch
  [ "$status" -eq 0 ] || tail -n 20 "$work/live.log" >&2
fi

if [ "$status" -eq 0 ]; then
  rm -rf "$work"
  echo
  echo "make demo: done, everything stopped"
  exit 0
fi
echo "make demo FAILED (exit $status); the launch's log: $work/launch.log" >&2
tail -n 20 "$work/launch.log" >&2
exit 1
