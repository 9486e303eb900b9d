#!/bin/bash
# Builds and runs every test (gtest unit tests of the core, rostest tests of the nodes), then
# prints one line "N passed, N failed, N skipped" and exits non-zero on any failure.
set -uo pipefail
source "$(dirname "$0")/env.sh"
cd "$LM_WS" || { echo "run_tests: no workspace at $LM_WS (make build makes it)" >&2; exit 2; }
rm -rf build/test_results
# -k: one test that fails to build does not keep the others from running.
catkin_make -k run_tests -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j"${LM_JOBS:-2}" \
  > "$LM_WS/run_tests.log" 2>&1
build_rc=$?
grep -E "^\[ +(OK|FAILED) +\]|^\[ +(PASSED|SKIPPED) +\]|SUMMARY|Test .* (passed|failed)|error:|Error [0-9]" "$LM_WS/run_tests.log" || true
summary=$(catkin_test_results build/test_results --all 2>&1)
results_rc=$?
echo "$summary" | grep -v "^Skipping" | tail -20
# catkin_test_results says which result files there are and whether any failed; it adds gtest's
# <testsuites> and <testsuite> totals together (each test counted twice), so the count below is
# of the <testcase> elements of those same files.
read -r tests failures errors skipped < <(/usr/bin/python3 - build/test_results <<'PY'
import sys, pathlib, xml.etree.ElementTree as ET
t = f = e = s = 0
for path in pathlib.Path(sys.argv[1]).rglob("*.xml"):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        e += 1
        continue
    for case in root.iter("testcase"):
        t += 1
        if case.find("failure") is not None: f += 1
        elif case.find("error") is not None: e += 1
        elif case.find("skipped") is not None or case.get("status") == "notrun": s += 1
print(t, f, e, s)
PY
)
failed=$((errors + failures))
passed=$((tests - failed - skipped))
if [ "$build_rc" -ne 0 ] && [ "$failed" -eq 0 ]; then failed=1; echo "run_tests: the build failed (see $LM_WS/run_tests.log)"; fi
if [ "$tests" -eq 0 ]; then failed=$((failed + 1)); echo "run_tests: no test ran"; fi
echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ] && [ "$results_rc" -eq 0 ]
