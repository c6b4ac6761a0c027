#!/usr/bin/env bash
# Every test: static checks, then pytest (pure core and built messages) beside
# the rostests and launch-file checks through catkin. Runs inside ./env.sh.
# Exits non-zero if anything failed; ends with each runner's summary line.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
status=0
summaries=()
# pytest's FAILED and ERROR lines of a log, under its summary line (CI shows only the summary)
quote_failed() {
  local why
  while read -r why; do summaries+=("  ${why:0:300}"); done < <(grep -E '^(FAILED|ERROR) ' "$1" | head -n 8)
}

# The pure core (test/unit, under 3.11 and under Python 3.8) runs in the
# background from the start, at the lowest priority (nice 19): it only
# computes, while the ROS tests run simulated arms that must keep up with the
# wall clock. At the same priority (3.8 first compiles the kernels, a cache of
# their own), a CI run's walkthrough simulator ran at a third of real time and
# tests judged over the pad's wall-clock seconds failed (a 2.5 s rest shorter
# than the fingers' closing). Niced, the pure core takes what the ROS tests
# leave, and both cores once they are done.
# (tools/unit_py38.sh; make test starts it before its build, LFD_PY38_LOG
# naming its log, and a fresh clone's build then leaves it a core.)
log38="${LFD_PY38_LOG:-}"
if [ -z "$log38" ]; then
  log38="$root/.ws/pytest38.log"
  tools/unit_py38.sh --start "$log38"
fi
log_unit="$root/.ws/pytest_unit.log"
nice -n 19 python -m pytest -q -p no:cacheprovider -n 2 --dist worksteal --durations=10 test/unit \
  >"$log_unit" 2>&1 &
job_unit=$!
started=$SECONDS
phase() { echo; echo "== $1 ($(date +%T), $((SECONDS - started)) s in)"; }

# The rostests and launch-file checks run in the background beside pytest: both
# mostly wait (simulated arms at real time, timeouts), and one after the other
# they left a core idle about half the time. Each rostest has a master of its
# own on a free port; no load limit (catkin_make's default -l stops at a busy
# machine's load). ROSTEST_WORKERS of them and TEST_WORKERS pytest workers at
# a time: 2 and 2 (fresh clones, 2026-12-25, once the 3.8 run had moved before
# the build and mico_sim built its markers only for a subscriber: alone 9.7
# min and 16.4 CPU-min against 11.5 and 20.6 with 3 and 3, the simulators 3.7
# simulated s behind against 14.1; beside a benchmark 14.4 against 15.0 min:
# the load the tests make for each other costs CPU. Before those changes 3 and
# 3 had kept the CPU busier than 2 and 2; 4 and 4 took longest).
build="$root/.ws/build"
rm -rf "$build/test_results/lfd_actions"
mapfile -t targets < <(make -C "$build" help 2>/dev/null | sed -n 's/^\.\.\. \(run_tests_lfd_actions_[^ ]*\)$/\1/p' \
  | grep -v -e '_pytest' | grep -E '^run_tests_lfd_actions_(rostest|roslaunch-check)$')
if [ ${#targets[@]} -gt 0 ]; then
  (cd "$root/.ws" && catkin_make -j"${ROSTEST_WORKERS:-2}" "${targets[@]}") >"$root/.ws/rostest.log" 2>&1 &
  jobros=$!
fi

phase "static checks (the rostests have started beside them)"
if tools/lint.sh; then summaries+=("lint: passed"); else summaries+=("lint: FAILED"); status=1; fi

phase "pytest: the integration tests (the pure core's run in the background)"
pytest_log="$root/.ws/pytest.log"
# In parallel (pytest-xdist): most integration tests wait on a private ROS master,
# a simulated arm or a timeout; the slow ones are collected first. Work stealing:
# xdist's default hands each worker a quarter of the tests up front, round robin,
# so the two workers that drew the long integration tests still had a queue of
# them when the other two ran out of tests (at 74 and 86 s of a 190 s run).
python -m pytest -q -p no:cacheprovider -n "${TEST_WORKERS:-2}" --dist worksteal --durations=25 \
  test/integration 2>&1 \
  | tee "$pytest_log"
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
summaries+=("pytest (integration): $(tail -n 1 "$pytest_log" | sed 's/=//g; s/^ *//; s/ *$//')")
quote_failed "$pytest_log"

phase "pytest, the pure core (test/unit; it ran in the background)"
wait "$job_unit"; rc_unit=$?
cat "$log_unit"
[ "$rc_unit" -eq 0 ] || status=1
summaries+=("pytest (pure core): $(tail -n 1 "$log_unit" | sed 's/=//g; s/^ *//; s/ *$//')")
quote_failed "$log_unit"

phase "rostest and launch-file checks (they ran beside pytest)"
if [ ${#targets[@]} -gt 0 ]; then
  wait "$jobros" || status=1
  grep -E '^\[(ROSTEST|ROSUNIT)\]|FAILURE|ERROR:|^SUMMARY|^ \* RESULT' "$root/.ws/rostest.log" | grep -v '^\s*$' | tail -n 60
  result="$(catkin_test_results "$build/test_results/lfd_actions" 2>&1)" || status=1
  echo "$result" | grep -v '^Summary' || true
  summaries+=("rostest: $(echo "$result" | tail -n 1)")
  # Name the failed ones in the summary too: CI shows only the output's tail.
  # With the first line of each failure's message: without it a rare failure on
  # CI's machine cannot be told from another (stop 36: mico_sim_jaco, cause unknown).
  while read -r failed; do
    summaries+=("  failed: ${failed##*/}")
    while read -r why; do
      summaries+=("    $why")
    done < <(xml="$failed"; [ -f "$xml" ] || xml="$build/test_results/lfd_actions/$failed"
             /usr/bin/python3 "$root/tools/junit_failures.py" "$xml" 2>&1 | head -n 8)
  done < <(echo "$result" | grep -v '^Summary' | grep -E '[1-9][0-9]* (errors|failures)' | cut -d: -f1)
else
  summaries+=("rostest: no rostest registered")
fi

phase "pytest, pure core under Python 3.8 (ROS Noetic's Python; it ran in the background)"
tools/unit_py38.sh --wait "$log38"; rc38=$?
if [ "$rc38" -eq 77 ]; then
  summaries+=("pytest (Python 3.8): skipped, no Python 3.8 interpreter on this machine (vermin still checks 3.8)")
else
  [ "$rc38" -eq 0 ] || status=1
  summaries+=("pytest (Python 3.8): $(tail -n 1 "$log38" | sed 's/=//g; s/^ *//; s/ *$//')")
  quote_failed "$log38"
fi

phase "summary"
printf '%s\n' "${summaries[@]}"
[ "$status" -eq 0 ] && echo "ALL TESTS PASSED" || echo "SOME TESTS FAILED"
exit "$status"
