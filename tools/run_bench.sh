#!/usr/bin/env bash
# make bench: every benchmarks/bench_*.py, one after another (so that ratios
# measured side by side hold), each printing its table and writing its
# figures to benchmarks/results/<name>.json. Runs inside ./env.sh.
# BENCH=name runs only benchmarks/bench_<name>.py.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
mkdir -p benchmarks/results
status=0
for script in benchmarks/bench_*.py; do
  [ -e "$script" ] || { echo "no benchmarks yet"; exit 0; }
  name="$(basename "$script" .py)"
  [ -n "${BENCH:-}" ] && [ "$name" != "bench_${BENCH}" ] && continue
  echo "== $name"
  python "$script" --output "benchmarks/results/$name.json" || { echo "$name FAILED"; status=1; }
  echo
done
exit "$status"
