#!/usr/bin/env bash
# Every test: static checks, pytest (pure core and built messages), then the
# rostests and launch-file checks through catkin. Runs inside ./env.sh.
# Exits non-zero if anything failed; ends with each runner's summary line.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
status=0
summaries=()

echo "== static checks"
if tools/lint.sh; then summaries+=("lint: passed"); else summaries+=("lint: FAILED"); status=1; fi

echo "== pytest"
pytest_log="$root/.ws/pytest.log"
python -m pytest -q -p no:cacheprovider test/unit test/integration 2>&1 | tee "$pytest_log"
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
summaries+=("pytest: $(tail -n 1 "$pytest_log" | sed 's/=//g; s/^ *//; s/ *$//')")

echo "== rostest and launch-file checks"
build="$root/.ws/build"
rm -rf "$build/test_results/lfd_actions"
mapfile -t targets < <(make -C "$build" help 2>/dev/null | sed -n 's/^\.\.\. \(run_tests_lfd_actions_[^ ]*\)$/\1/p' \
  | grep -v -e '_pytest' | grep -E '^run_tests_lfd_actions_(rostest|roslaunch-check)$')
if [ ${#targets[@]} -gt 0 ]; then
  (cd "$root/.ws" && catkin_make "${targets[@]}") >"$root/.ws/rostest.log" 2>&1 || status=1
  grep -E '^\[(ROSTEST|ROSUNIT)\]|FAILURE|ERROR:|^SUMMARY|^ \* RESULT' "$root/.ws/rostest.log" | grep -v '^\s*$' | tail -n 60
  result="$(catkin_test_results "$build/test_results/lfd_actions" 2>&1)" || status=1
  echo "$result" | grep -v '^Summary' || true
  summaries+=("rostest: $(echo "$result" | tail -n 1)")
else
  summaries+=("rostest: no rostest registered")
fi

echo
echo "== summary"
printf '%s\n' "${summaries[@]}"
[ "$status" -eq 0 ] && echo "ALL TESTS PASSED" || echo "SOME TESTS FAILED"
exit "$status"
