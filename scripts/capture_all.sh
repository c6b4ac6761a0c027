#!/usr/bin/env bash
# capture_all.sh: record what the arm and its camera publish, with rosbag,
# into a timestamped, lz4-compressed bag; stop cleanly on Ctrl-C or SIGTERM,
# or when the disk fills, and say what was written. See `capture_all.sh --help`.
set -uo pipefail

usage() {
  cat <<'EOF'
usage: rosrun lfd_actions capture_all.sh [-o DIR] [--driver jaco|kinova] [--no-camera]
                                         [--camera NS] [--split-size MB] [--duration T]
                                         [--min-space SIZE] [-- extra rosbag record arguments]
       rosrun lfd_actions capture_all.sh --export BAG [-o DIR] [--images] [--clouds]

Records the arm driver's finger position, joint efforts, joint states and tool
pose, the commands it receives (Cartesian velocity, finger goals), and the
camera's point cloud and RGB video, until Ctrl-C or SIGTERM (or
for --duration, or until the disk is full: exit status 3), into
DIR/capture_<date>.bag (default DIR:
~/.ros/lfd_actions/captures). Topic names follow the driver generation and
are relative, so ROS_NAMESPACE and remapping apply.

  -o, --output DIR     where bags go (with --export: where the files go)
  --driver NAME        jaco (2016 lab driver, default) or kinova (kinova-ros)
  --driver-prefix NS   the kinova driver's node name (default m1n6s200_driver)
  --no-camera          do not record the camera topics
  --camera NS          camera namespace (default xtion_camera)
  --split-size MB      start a new bag every MB megabytes
  --duration T         stop after T (seconds, or with m/h: 90, 5m, 1h)
  --min-space SIZE     stop cleanly when less than SIZE is free on DIR's disk
                       (bytes, or with k/M/G: 500M; default 1G, rosbag's own)
  --export BAG         convert a finished bag to one CSV per topic
  --images, --clouds   with --export: images as PNG, point clouds as PCD
  -h, --help           this help
EOF
}

fail() { echo "capture_all.sh: $*" >&2; echo "try: capture_all.sh --help" >&2; exit 2; }

out_dir=""
driver="jaco"
kinova_prefix="m1n6s200_driver"
camera=1
camera_ns="xtion_camera"
split_size=""
duration=""
min_space="1G"
export_bag=""
export_flags=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o|--output) [ $# -ge 2 ] || fail "$1 needs a directory"; out_dir="$2"; shift 2 ;;
    --driver) [ $# -ge 2 ] || fail "--driver needs jaco or kinova"; driver="$2"; shift 2 ;;
    --driver-prefix) [ $# -ge 2 ] || fail "--driver-prefix needs a name"; kinova_prefix="$2"; shift 2 ;;
    --no-camera) camera=0; shift ;;
    --camera) [ $# -ge 2 ] || fail "--camera needs a namespace"; camera_ns="$2"; shift 2 ;;
    --split-size) [ $# -ge 2 ] || fail "--split-size needs megabytes"; split_size="$2"; shift 2 ;;
    --duration) [ $# -ge 2 ] || fail "--duration needs a time"; duration="$2"; shift 2 ;;
    --min-space) [ $# -ge 2 ] || fail "--min-space needs a size"; min_space="$2"; shift 2 ;;
    --export) [ $# -ge 2 ] || fail "--export needs a bag"; export_bag="$2"; shift 2 ;;
    --images) export_flags+=(--images); shift ;;
    --clouds) export_flags+=(--clouds); shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *:=*) shift ;;  # roslaunch's __name:= and __log:= arguments
    *) fail "unknown argument '$1'" ;;
  esac
done

case "$driver" in jaco|kinova) ;; *) fail "--driver must be jaco or kinova, not '$driver'" ;; esac
[ -z "$split_size" ] || [[ "$split_size" =~ ^[1-9][0-9]*$ ]] || fail "--split-size must be a whole number of MB, not '$split_size'"
[ -z "$duration" ] || [[ "$duration" =~ ^[0-9]+(\.[0-9]+)?[smh]?$ ]] || fail "--duration must look like 90, 30s, 5m or 1h, not '$duration'"
[[ "$min_space" =~ ^[0-9]+[kKMG]?$ ]] || fail "--min-space must look like 0, 500k, 200M or 1G, not '$min_space'"

if [ -n "$export_bag" ]; then
  [ -f "$export_bag" ] || fail "no such bag: $export_bag"
  exec rosrun lfd_actions export_bag ${out_dir:+-o "$out_dir"} "${export_flags[@]}" "$export_bag"
fi
[ ${#export_flags[@]} -eq 0 ] || fail "--images and --clouds go with --export"

if [ "$driver" = jaco ]; then
  topics=(mico_arm_driver/out/finger_position mico_arm_driver/out/joint_efforts joint_states
          mico_arm_driver/out/tool_position)
  commands=(mico_arm_driver/in/cartesian_velocity mico_arm_driver/fingers/finger_positions/goal)
else
  # kinova_robot.launch leaves the joint states on the driver's out/joint_state
  topics=("$kinova_prefix/out/finger_position" "$kinova_prefix/out/joint_torques"
          "$kinova_prefix/out/joint_state" "$kinova_prefix/out/tool_pose")
  commands=("$kinova_prefix/in/cartesian_velocity" "$kinova_prefix/fingers_action/finger_positions/goal")
fi
[ "$camera" = 1 ] && topics+=("$camera_ns/depth_registered/points" "$camera_ns/rgb/image_raw")
# What the driver is told (export_dataset's actions): silent while nobody drives, so not expected.

rostopic list >/dev/null 2>&1 || { echo "capture_all.sh: no ROS master at ${ROS_MASTER_URI:-http://localhost:11311}" >&2; exit 1; }

out_dir="${out_dir:-$HOME/.ros/lfd_actions/captures}"
mkdir -p "$out_dir" || exit 1

# The disk: rosbag checks its free space only every 20 s, and then merely stops
# writing while it keeps running (its "Disabling recording" goes to its log);
# a write that fails kills it with the bag unclosed. So we look every half
# second ourselves, and stop rosbag cleanly while there is room to close the bag.
min_space_kb="$(echo "$min_space" | awk '{ n = $0 + 0; u = substr($0, length($0));
  if (u == "k" || u == "K") n *= 1; else if (u == "M") n *= 1024; else if (u == "G") n *= 1048576;
  else n /= 1024; printf "%d", n }')"
free_kb() { df -Pk "$out_dir" 2>/dev/null | awk 'NR == 2 { print $4 }'; }
free_now="$(free_kb)"
if [ -n "$free_now" ] && [ "$free_now" -lt "$min_space_kb" ]; then
  echo "capture_all.sh: the disk is full: ${free_now} kB free on $out_dir, under --min-space $min_space: not recording" >&2
  exit 3
fi
marker="$(mktemp "$out_dir/.capture_started.XXXXXX")" || exit 1
log="$(mktemp "${TMPDIR:-/tmp}/capture_all.XXXXXX")"   # not on the disk that may fill
trap 'rm -f "$marker" "$log"' EXIT

record=(rosbag record --lz4 -o "$out_dir/capture")
[ -n "$split_size" ] && record+=(--split "--size=$split_size")
[ -n "$duration" ] && record+=("--duration=$duration")
# After --, rosbag's wrapper hands arguments to its recorder as they are.
record+=("${extra[@]}" -- "--min-space=$(echo "$min_space" | tr K k)" "${topics[@]}" "${commands[@]}")

echo "Recording ${#topics[@]} topics and the driver's commands into $out_dir (Ctrl-C to stop):"
printf '  %s\n' "${topics[@]}" "${commands[@]}"
# rosbag runs in its own session, so that a Ctrl-C reaches it exactly once,
# from us, and we can wait for it to close its bag. `rosbag record` is a
# wrapper around a recorder process: signal the whole group.
setsid "${record[@]}" >"$log" 2>&1 &
recorder=$!
stop() { kill -INT -- "-$recorder" 2>/dev/null || kill -INT "$recorder" 2>/dev/null; }
trap stop INT TERM
full_note="$(mktemp "${TMPDIR:-/tmp}/capture_all_full.XXXXXX")"
trap 'rm -f "$marker" "$log" "$full_note"' EXIT
disk_full_reason() {  # prints why the disk counts as full, or nothing
  local free
  free="$(free_kb)"
  if [ -n "$free" ] && [ "$free" -lt "$min_space_kb" ]; then
    echo "${free} kB free on $out_dir, under --min-space $min_space"
  elif grep -q -e "Disabling recording" -e "Problem writing" -e "No space left" "$log"; then
    echo "rosbag: $(grep -m1 -o -e "Less than.*" -e "Problem writing.*" -e "No space left.*" "$log" \
      | sed 's/\x1b\[[0-9;]*m//g')"
  fi
}
# The disk is watched by a process of its own. This shell only waits (the
# builtin): bash runs a trap at once during `wait`, but a SIGINT that comes
# while a foreground command (df, grep) runs is dropped when that command
# exits normally, and Ctrl-C would then be lost.
(
  trap - INT TERM
  while kill -0 "$recorder" 2>/dev/null; do
    sleep 0.5
    reason="$(disk_full_reason)"
    if [ -n "$reason" ]; then
      echo "$reason" >"$full_note"
      echo "capture_all.sh: the disk is full ($reason): stopping" >&2
      stop
      break
    fi
  done
) &
watcher=$!
while kill -0 "$recorder" 2>/dev/null; do
  wait "$recorder" 2>/dev/null   # a signal ends the wait at once, and the trap runs
done
kill "$watcher" 2>/dev/null
wait "$watcher" 2>/dev/null
disk_full="$(cat "$full_note" 2>/dev/null)"
[ -n "$disk_full" ] || disk_full="$(disk_full_reason)"   # rosbag may have died of a failed write
# The wrapper can exit before its recorder has closed the bag: wait for the
# whole group (up to a minute: closing a large bag takes a while).
for _ in $(seq 600); do
  pgrep -g "$recorder" >/dev/null 2>&1 || break
  sleep 0.1
done
trap - INT TERM

status=0
found=0
for bag in "$out_dir"/capture_*.bag "$out_dir"/capture_*.bag.active; do
  [ -e "$bag" ] && [ "$bag" -nt "$marker" ] || continue
  found=1
  if [[ "$bag" == *.active ]]; then
    # rosbag died before it closed the bag (killed, or its machine went
    # away): rebuild the index in place (rosbag keeps the original as
    # *.orig.active until the rebuilt bag is known to read back).
    fixed="${bag%.active}"
    if [ -n "$disk_full" ]; then
      # rosbag reindex first copies the bag, for which a full disk has no room:
      # rebuild the index in place instead (the broken tail is cut off).
      # (export_bag reads the rebuilt bag back before it answers)
      if rosrun lfd_actions export_bag --reindex-in-place "$bag" >/dev/null 2>&1 \
          && mv -f "$bag" "$fixed"; then
        echo "$bag was not closed cleanly (the disk is full); reindexed in place into $fixed"
        bag="$fixed"
      else
        echo "capture_all.sh: $bag was not closed cleanly and could not be reindexed in place" \
             "on the full disk: free some space and run rosbag reindex $bag" >&2
        status=1
        continue
      fi
    elif rosbag reindex -q -f "$bag" >/dev/null 2>&1 && mv -f "$bag" "$fixed" \
        && rosrun lfd_actions export_bag --summary "$fixed" >/dev/null 2>&1; then
      rm -f "${bag%.bag.active}.bag.orig.active"
      echo "$bag was not closed cleanly; reindexed into $fixed"
      bag="$fixed"
    else
      echo "capture_all.sh: $bag was not closed cleanly and could not be reindexed" \
           "(original kept as ${bag%.bag.active}.bag.orig.active)" >&2
      status=1
      continue
    fi
  else
    echo "$bag closed cleanly"
  fi
  rosrun lfd_actions export_bag --summary $(printf -- '--expect %s ' "${topics[@]}") "$bag" || status=1
done
if [ "$found" = 0 ]; then
  echo "capture_all.sh: rosbag wrote no bag; its output:" >&2
  cat "$log" >&2
  status=1
fi
if [ -n "$disk_full" ]; then
  echo "capture_all.sh: the disk is full ($disk_full): recording stopped; the bags above hold what was recorded until then" >&2
  status=3
fi
exit "$status"
