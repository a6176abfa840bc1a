#!/bin/sh
# CLI tests: tests/cli/<group>/<name>.sh, each run in a fresh scratch folder, with
# optional <name>.sh.exit (expected exit code, default 0), <name>.sh.stdout.exact,
# <name>.sh.stdout.glob and <name>.sh.stderr.glob (shell patterns: * matches newlines).
#   run.sh [--preserve] [--update] [GROUP/NAME ...]
#   --preserve  keep the scratch folders (printed)   --update  rewrite .stdout.exact files
# The environment: VOLBAKE (the binary), TOOLS (tests/tools), PY (Debian's python3),
# EXEC_PREFIX (e.g. "valgrind -q") is put in front of every volbake call via $VB.
# A failure prints the script's last commands from a second run under sh -x ("failed here").
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
preserve=0; update=0
while [ $# -gt 0 ]; do
  case "$1" in
    --preserve) preserve=1; shift ;;
    --update) update=1; shift ;;
    *) break ;;
  esac
done
# runner hygiene: nothing from the caller's environment changes volbake's behaviour
for v in $(env | sed -n 's/^\(VOLBAKE_[A-Z_]*\)=.*/\1/p'); do unset "$v"; done
unset NO_COLOR
: "${VOLBAKE:=$root/build/volbake}"
export VOLBAKE TOOLS="$root/tests/tools" PY=/usr/bin/python3 ROOT="$root"
export VB="${EXEC_PREFIX:+$EXEC_PREFIX }$VOLBAKE"

if [ $# -gt 0 ]; then
  list=$(for t in "$@"; do echo "$here/${t%.sh}.sh"; done)
else
  list=$(find "$here" -mindepth 2 -name '*.sh' | sort)
fi
passed=0; failed=0; failures=""
scratch_root=$(mktemp -d "${TMPDIR:-/tmp}/volbake-cli.XXXXXX")
for t in $list; do
  name=${t#"$here"/}
  dir="$scratch_root/$(echo "${name%.sh}" | tr / _)"
  mkdir -p "$dir"
  start=$(date +%s)
  (cd "$dir" && sh "$t" >"$dir/.stdout" 2>"$dir/.stderr"); rc=$?
  secs=$(( $(date +%s) - start ))
  want=0; [ -f "$t.exit" ] && want=$(cat "$t.exit")
  why=""
  [ "$rc" = "$want" ] || why="exit $rc, expected $want"
  if [ -z "$why" ] && [ -f "$t.stdout.exact" ]; then
    if [ "$update" = 1 ]; then cp "$dir/.stdout" "$t.stdout.exact"
    elif ! cmp -s "$dir/.stdout" "$t.stdout.exact"; then why="stdout differs from $(basename "$t").stdout.exact"; fi
  fi
  for stream in stdout stderr; do
    if [ -z "$why" ] && [ -f "$t.$stream.glob" ]; then
      pat=$(cat "$t.$stream.glob"); got=$(cat "$dir/.$stream")
      # shellcheck disable=SC2254
      case "$got" in $pat) ;; *) why="$stream does not match $(basename "$t").$stream.glob" ;; esac
    fi
  done
  if [ -z "$why" ]; then
    passed=$((passed + 1)); echo "ok   $name (${secs}s)"
  else
    failed=$((failed + 1)); failures="$failures $name"
    echo "FAIL $name: $why"
    echo "---- stdout"; tail -n 20 "$dir/.stdout"; echo "---- stderr"; tail -n 20 "$dir/.stderr"
    # the failing command: the script again under sh -x in a fresh folder (only on a
    # failure, so a passing run costs nothing; the trace cannot share the first run's
    # stderr, which the .glob files and the scripts' own 2> redirections read)
    mkdir -p "$dir.trace"
    (cd "$dir.trace" && sh -x "$t" >"$dir.trace/.out" 2>&1); trc=$?
    echo "---- last commands (sh -x, a second run: exit $trc)"
    grep '^+' "$dir.trace/.out" | tail -n 6 | sed '$s/^/failed here: /'
    echo "----"
  fi
done
if [ "$preserve" = 1 ]; then echo "scratch folders kept in $scratch_root"; else rm -rf "$scratch_root"; fi
[ -n "$failures" ] && echo "failed:$failures"
echo "$passed $failed" > "$root/build/.cli-counts" 2>/dev/null
echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
