#!/bin/sh
# Runs every unit-test binary given; prints one total line and fails if any test failed.
passed=0; failed=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export VB_TEST_TMP="$tmp"
for t in "$@"; do
  out=$($EXEC_PREFIX "$t" 2>&1); rc=$?
  p=$(printf '%s\n' "$out" | sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' | tail -n1)
  f=$(printf '%s\n' "$out" | sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' | tail -n1)
  p=${p:-0}; f=${f:-0}
  if [ "$rc" != 0 ] && [ "$f" = 0 ]; then f=1; fi   # crashed before cmocka's summary
  if [ "$f" != 0 ]; then printf '%s\n' "$out"; echo "FAIL $(basename "$t")"; else echo "ok   $(basename "$t") ($p)"; fi
  passed=$((passed + p)); failed=$((failed + f))
done
mkdir -p build
echo "$passed $failed" > build/.unit-counts
echo "unit: $passed passed, $failed failed"
[ "$failed" = 0 ]
