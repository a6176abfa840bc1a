# The project documents itself: no shipped document points at a folder a user's clone does
# not have (issue 10 item 14).
set -e
if grep -n '\.\./shared' "$ROOT/README.md" "$ROOT/man/volbake.1" "$ROOT"/tests/fuzz/README.md; then
  echo "a document points at the shared folder outside the clone" >&2; exit 1
fi
