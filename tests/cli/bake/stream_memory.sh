# Dense containers are streamed (issue 13): .ktx2 (with and without zstd) and .raw are packed
# slab by slab into the file, so writing one adds at most a slab, zstd's window and its
# tables to the bake's peak RSS, never the dense texture (here rgba32f, 40 MB) or a copy of
# it.  Peak RSS of each run is its own (ru_maxrss of a child of this small python process),
# compared with the same bake's --dry-run (read, active set, kernel; no write).  The bytes
# stay those of the whole texture encoded at once (test_ktx2 slabs_identical, golden files).
set -e
$VB synth torus --resolution 192 -q -o t
$PY - "$VB" <<'PY'
import os, resource, subprocess, sys
vb = sys.argv[1].split()
def peak(*args):
    # a fresh process per run: ru_maxrss of the children is a running maximum
    out = subprocess.run([sys.executable, "-c",
        "import resource, subprocess, sys\n"
        "subprocess.run(sys.argv[1:], check=True)\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"] + vb + list(args),
        check=True, capture_output=True, text=True).stdout
    return int(out.split()[-1]) / 1024.0
base = ["bake", "t.gltf", "t.vdb", "-f", "rgba32f", "-q", "--force"]
dry = peak(*base, "-o", "d.ktx2", "--dry-run")
dense = 0
for out, extra in (("z.ktx2", ["--zstd=3"]), ("r.raw", [])):
    mb = peak(*base, "-o", out, *extra)
    print(out, "peak %.1f MB, dry run %.1f MB" % (mb, dry))
    assert mb <= dry + 8.0, (out, mb, dry)
assert os.path.getsize("r.raw") > 30 << 20  # the dense bytes that are never whole in memory
PY
