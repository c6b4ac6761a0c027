#!/usr/bin/env bash
# link_package.sh ROOT DIR: make DIR a directory of links to ROOT's top-level
# entries (../../../NAME, as DIR is ROOT/.ws/src/PACKAGE). Links already
# right are left alone and only stale ones removed: a build while tests run
# (any ./env.sh after an edit) must not take the package away from the
# launches under way, even for a moment.
set -euo pipefail
root="$1"
package_dir="$2"
[ -L "$package_dir" ] && rm -f "$package_dir"
mkdir -p "$package_dir"
for link in "$package_dir"/*; do
  if [ -L "$link" ] && [ ! -e "$root/$(basename "$link")" ]; then rm -f "$link"; fi
done
for entry in "$root"/*; do
  name="$(basename "$entry")"
  if [ "$(readlink "$package_dir/$name" 2>/dev/null)" != "../../../$name" ]; then
    ln -sfn "../../../$name" "$package_dir/$name"
  fi
done
