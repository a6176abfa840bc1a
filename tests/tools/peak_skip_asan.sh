# Sourced by the bake/peak_memory tests (issue 13): skips the test (exit 0) in an ASan build,
# whose quarantine keeps freed blocks resident.
if ldd "$VOLBAKE" 2>/dev/null | grep -q libasan; then echo "ASan build: peak RSS not measured"; exit 0; fi
