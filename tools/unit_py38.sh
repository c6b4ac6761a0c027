#!/usr/bin/env bash
# The pure core's tests (test/unit) under Python 3.8, ROS Noetic's Python, in
# .venv38 (requirements-py38.txt): its kernels first, then the tests.
#   tools/unit_py38.sh            in the foreground; exits 77 if no 3.8 is found
#   tools/unit_py38.sh --start L  in the background at nice 19, output in L,
#                                 its exit status in L.rc when it ends
#   tools/unit_py38.sh --wait L   wait for that run; print L, exit with its status
#   tools/unit_py38.sh --stop L   end that run (make test, when its build failed)
# make test starts it before it builds (it needs neither the venv nor the
# catkin workspace): a fresh clone's build leaves a core idle most of its
# minute and a half, and this run used to start only after it.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
case "${1:-}" in
  --start)
    log="$2"
    rm -f "$log" "$log.rc" "$log.rc.part"
    # a process group of its own (setsid), so that --stop ends all of it
    setsid bash -c 'nice -n 19 "$0" >"$1" 2>&1; echo $? >"$1.rc.part"; mv "$1.rc.part" "$1.rc"' \
      "$0" "$log" </dev/null >/dev/null 2>&1 &
    echo $! >"$log.pid"
    exit 0 ;;
  --stop)
    kill -- "-$(cat "$2.pid")" 2>/dev/null
    exit 0 ;;
  --wait)
    log="$2"
    while [ ! -f "$log.rc" ]; do
      if ! kill -0 "$(cat "$log.pid" 2>/dev/null)" 2>/dev/null && [ ! -f "$log.rc" ]; then
        sleep 1; [ -f "$log.rc" ] || { cat "$log" 2>/dev/null; echo "the Python 3.8 run ended without a status"; exit 1; }
      fi
      sleep 1
    done
    cat "$log"
    exit "$(cat "$log.rc")" ;;
esac

py38=""
for candidate in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.8*/bin/python /usr/bin/python3.8 "$(command -v python3.8 || true)"; do
  # pyenv's shims exist even where they cannot run: try each one
  if [ -x "$candidate" ] && "$candidate" -c 'import sys; assert sys.version_info[:2] == (3, 8)' 2>/dev/null; then
    py38="$candidate"; break
  fi
done
[ -n "$py38" ] || { echo "no Python 3.8 interpreter on this machine"; exit 77; }
venv38="$root/.venv38"
if [ ! -f "$venv38/.installed" ] || [ requirements-py38.txt -nt "$venv38/.installed" ]; then
  echo "Setting up .venv38 from $py38"
  "$py38" -m venv "$venv38" && "$venv38/bin/python" -m pip install -q --disable-pip-version-check \
    -r requirements-py38.txt 2>&1 | { grep -v "is ignored: it is neither a file nor a directory" || true; }
  touch "$venv38/.installed"
fi
# Its kernels first, in one process, then the tests with two workers: two
# workers compiling the same kernels would each do the work, and once the
# ROS tests are done this run has both cores to itself.
env PYTHONPATH="$root/src" "$venv38/bin/python" tools/warm_kernels.py
exec env -u PYTHONPATH "$venv38/bin/python" -m pytest -q -p no:cacheprovider -n 2 --dist worksteal test/unit
