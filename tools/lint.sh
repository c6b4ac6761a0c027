#!/usr/bin/env bash
# Static checks: ruff (ruff.toml), Python 3.8 compatibility (ROS Noetic labs) and catkin_lint.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
status=0
python_files=(src scripts test benchmarks)
# The scripts without an extension are Python too: ruff is handed them by name.
python_scripts=($(grep -l -r '^#!/usr/bin/env python3' scripts test 2>/dev/null))
if ruff check --quiet src test benchmarks tools "${python_scripts[@]}"; then
  echo "ruff: clean"
else
  echo "ruff: problems above (settings in ruff.toml)"; status=1
fi
if vermin -q --no-tips --violations -t=3.8- --eval-annotations --backport dataclasses --backport typing "${python_files[@]}" "${python_scripts[@]}" >/tmp/lfd_vermin.$$ 2>&1; then
  echo "vermin: every file runs on Python 3.8"
else
  cat /tmp/lfd_vermin.$$; echo "vermin: code needs a Python newer than 3.8"; status=1
fi
rm -f /tmp/lfd_vermin.$$
# Lint through a link named like the package: the checkout's own folder name
# may differ (catkin_lint insists they match).
view="$(mktemp -d)"
ln -s "$root" "$view/lfd_actions"
if catkin_lint -q -W2 --strict "$view/lfd_actions" compat/jaco_msgs compat/kinova_msgs 2>&1 \
    | grep -v -e "cannot load rosdep database" -e "unknown dependencies will be ignored"; [ "${PIPESTATUS[0]}" -eq 0 ]; then
  echo "catkin_lint: clean"
else
  echo "catkin_lint: problems above"; status=1
fi
rm -rf "$view"
exit "$status"
