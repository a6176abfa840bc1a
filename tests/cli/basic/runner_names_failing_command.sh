# tests/cli/run.sh names the command a failing script stopped at (issue 11): a copy of
# the runner over a folder with one failing script
set -e
mkdir -p t/cli/g t/build
cp "$ROOT/tests/cli/run.sh" t/cli/run.sh
printf 'set -e\ntrue\nfalse\necho never\n' > t/cli/g/stops.sh
printf 'if true; then exit 7; fi\n' > t/cli/g/exits.sh
if sh t/cli/run.sh > out.txt 2>&1; then exit 5; fi
grep -q '^FAIL g/stops.sh: exit 1, expected 0' out.txt
grep -q '^failed here: + false$' out.txt
grep -q '^FAIL g/exits.sh: exit 7, expected 0' out.txt
grep -q '^failed here: + exit 7$' out.txt
if grep -q never out.txt; then exit 6; fi
