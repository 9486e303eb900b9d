#!/bin/bash
# Builds and runs every test (gtest unit tests of the core, rostest tests of the nodes), then
# prints one line "N passed, N failed" and exits non-zero on any failure.
set -uo pipefail
source "$(dirname "$0")/env.sh"
cd "$LM_WS"
rm -rf build/test_results
catkin_make run_tests -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j"${LM_JOBS:-2}" \
  | tee "$LM_WS/run_tests.log" | grep -E "^\[ +(OK|FAILED|RUN) +\]|^\[ (PASSED|SKIPPED) \]|tests? (passed|failed)|rostest|Error|error:" || true
build_rc=${PIPESTATUS[0]}
summary=$(catkin_test_results build/test_results --all 2>&1)
results_rc=$?
echo "$summary" | grep -v "^Skipping" | tail -20
line=$(echo "$summary" | grep -E "^Summary:" | tail -1)
tests=$(echo "$line" | sed -nE 's/.* ([0-9]+) tests.*/\1/p'); tests=${tests:-0}
errors=$(echo "$line" | sed -nE 's/.* ([0-9]+) errors.*/\1/p'); errors=${errors:-0}
failures=$(echo "$line" | sed -nE 's/.* ([0-9]+) failures.*/\1/p'); failures=${failures:-0}
skipped=$(echo "$line" | sed -nE 's/.* ([0-9]+) skipped.*/\1/p'); skipped=${skipped:-0}
failed=$((errors + failures))
passed=$((tests - failed - skipped))
if [ "$build_rc" -ne 0 ] && [ "$failed" -eq 0 ]; then failed=1; echo "run_tests: the build failed (see $LM_WS/run_tests.log)"; fi
if [ "$tests" -eq 0 ]; then failed=$((failed + 1)); echo "run_tests: no test ran"; fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$results_rc" -eq 0 ]
