#!/usr/bin/env bash
# Build the catkin workspace kept in .ws/ (ignored by git): this package and,
# where the lab's real driver message packages are not installed, the
# stand-ins under compat/.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
python="$root/.venv/bin/python"
ws="$root/.ws"
mkdir -p "$ws/src"
# The package in the workspace is a directory of links to the checkout's
# top-level entries, not a link to the checkout itself: rosrun searches the
# package directory following links, and must not wander into .ws or .venv.
"$root/tools/link_package.sh" "$root" "$ws/src/lfd_actions"
for package in jaco_msgs kinova_msgs; do
  # Look for the real package outside this workspace.
  found="$(env -u ROS_PACKAGE_PATH -u CMAKE_PREFIX_PATH rospack find "$package" 2>/dev/null || true)"
  if [ -n "$found" ] && [[ "$found" != "$root"/* ]]; then
    rm -f "$ws/src/$package"
    echo "Using the installed $package at $found"
  elif [ "$(readlink "$ws/src/$package" 2>/dev/null)" != "../../compat/$package" ]; then
    ln -sfn "../../compat/$package" "$ws/src/$package"
  fi
done
cd "$ws"
args=(-DPYTHON_EXECUTABLE="$python" -DCATKIN_ENABLE_TESTING=ON -DCMAKE_BUILD_TYPE=Release)
# --force-cmake: the CMakeLists globs launch and test files, so new ones
# need a configure; and on a fresh workspace catkin caches the environment
# before the devel space exists, so its python path is missing until cmake
# runs once more.
runs=1
[ -f build/CMakeCache.txt ] || runs=2
: >build.log
for _ in $(seq "$runs"); do
  catkin_make --force-cmake "${args[@]}" >>build.log 2>&1 || {
    tail -40 build.log; echo "catkin_make failed: see $ws/build.log" >&2; exit 1; }
done
