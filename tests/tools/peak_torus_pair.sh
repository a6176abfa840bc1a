# Sourced by the bake/peak_memory tests (issue 13): `TORUS_RES=N . "$TOOLS/peak_torus_pair.sh"`.
# Skips the test in an ASan build (peak_skip_asan.sh); else makes the synth torus at TORUS_RES
# (t.*) and at 16^3 (b.*: the baseline bake, the same mesh) and t's `info --json` (info.json:
# its leaf count) for tests/tools/peak_rss.py.
. "$TOOLS/peak_skip_asan.sh"
$VB synth torus --resolution "$TORUS_RES" -q -o t
$VB synth torus --resolution 16 -q -o b
cmp t.bin b.bin # the same mesh
$VB info t.vdb --json > info.json
