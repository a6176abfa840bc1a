#!/bin/sh
# make test: the unit tests (binaries given as arguments), then the CLI tests; the last
# line is the total.
root=$(cd "$(dirname "$0")/.." && pwd)
rm -f "$root/build/.unit-counts" "$root/build/.cli-counts"
sh "$root/tests/unit/run.sh" "$@"; u=$?
sh "$root/tests/cli/run.sh"; c=$?
up=0; uf=1; cp=0; cf=1
[ -f "$root/build/.unit-counts" ] && read -r up uf < "$root/build/.unit-counts"
[ -f "$root/build/.cli-counts" ] && read -r cp cf < "$root/build/.cli-counts"
[ "$u" != 0 ] && [ "$uf" = 0 ] && uf=1
[ "$c" != 0 ] && [ "$cf" = 0 ] && cf=1
echo "tests: $((up + cp)) passed, $((uf + cf)) failed"
[ "$u" = 0 ] && [ "$c" = 0 ]
