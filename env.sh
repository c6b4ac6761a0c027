#!/usr/bin/env bash
# The project's environment: the venv's Python with rospy and the built
# catkin workspace.
#   ./env.sh CMD [ARGS...]   build if needed, then run CMD inside it
#   source env.sh            set up this shell (builds first if never built)
_lfd_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  make -s -C "$_lfd_root" build >&2 || exit 1
elif [ ! -f "$_lfd_root/.ws/devel/setup.bash" ]; then
  make -s -C "$_lfd_root" build >&2 || return 1
fi
# setup.bash passes the caller's arguments on to catkin's _setup_util.py,
# which would take them for its own: source it with none.
_lfd_args=("$@")
set --
# shellcheck disable=SC1091
source "$_lfd_root/.ws/devel/setup.bash"
set -- "${_lfd_args[@]}"
unset _lfd_args
export VIRTUAL_ENV="$_lfd_root/.venv"
case ":$PATH:" in
  *":$VIRTUAL_ENV/bin:"*) ;;
  *) export PATH="$VIRTUAL_ENV/bin:$PATH" ;;
esac
export LFD_ACTIONS_ROOT="$_lfd_root"
if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  [ $# -gt 0 ] || { echo "usage: ./env.sh CMD [ARGS...]  or  source env.sh" >&2; exit 2; }
  exec "$@"
fi
unset _lfd_root
